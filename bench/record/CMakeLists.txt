# Google Benchmark figures for recording; built by default, never run by ctest.
# bench_record: tt::mcap alone (write and read rate, bytes per message per compression).
add_executable(bench_record bench_record.cpp)
target_link_libraries(bench_record PRIVATE tt::mcap tt::test_samples benchmark::benchmark)
tt_warnings(bench_record)

# bench_record_dds: tt-record and tt-replay as processes over DDS (domains 120, 121): the rate tt-record
# sustains without loss, bytes per message, replay timing error at rate 1.
add_executable(bench_record_dds bench_record_dds.cpp)
# process.hpp, and the spawn.hpp it uses
target_include_directories(bench_record_dds PRIVATE "${PROJECT_SOURCE_DIR}/tests/record"
                           "${PROJECT_SOURCE_DIR}/tests/support")
target_link_libraries(bench_record_dds PRIVATE tt::mcap tt::dds tt::msgs tt::test_samples benchmark::benchmark)
target_compile_definitions(bench_record_dds PRIVATE
  "TT_LOCAL_PROFILE=\"${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml\""
  "TT_RECORD_EXE=\"$<TARGET_FILE:tt-record>\""
  "TT_REPLAY_EXE=\"$<TARGET_FILE:tt-replay>\"")
add_dependencies(bench_record_dds tt-record tt-replay)
tt_warnings(bench_record_dds)
