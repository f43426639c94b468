# bench_loop_latency: the control loop's latency beside a plain Fast DDS ping-pong, in wall-clock time
# (issue 4 item 7). A program that starts the real services as child processes; built by default, never run
# by ctest (it takes ~20 s of wall time and its figures depend on the machine's load).
add_executable(bench_loop_pingpong pingpong.cpp)
target_link_libraries(bench_loop_pingpong PRIVATE tt::dds tt::cli nlohmann_json::nlohmann_json)
tt_warnings(bench_loop_pingpong)

add_executable(bench_loop_latency bench_loop_latency.cpp)
target_link_libraries(bench_loop_latency PRIVATE tt::dds tt::cli nlohmann_json::nlohmann_json)
# The child-process helper of the integration tests (header only); tests/ is not always configured.
if(TARGET tt::test_support)
  target_link_libraries(bench_loop_latency PRIVATE tt::test_support)
else()
  target_include_directories(bench_loop_latency PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
endif()
# The binaries it starts by default are those of this build; they are built with it.
target_compile_definitions(bench_loop_latency PRIVATE "TT_BENCH_BIN_DIR=\"$<TARGET_FILE_DIR:bench_loop_pingpong>\""
                           "TT_BENCH_KEYSTORE_SCRIPT=\"${PROJECT_SOURCE_DIR}/deploy/security/make-keystore.sh\"")
add_dependencies(bench_loop_latency bench_loop_pingpong tt-twin tt-ik tt-planner tt-mission)
tt_warnings(bench_loop_latency)
