# Google Benchmark figures for recording; built by default, never run by ctest.
add_executable(bench_record bench_record.cpp)
target_link_libraries(bench_record PRIVATE tt::mcap tt::test_samples benchmark::benchmark)
tt_warnings(bench_record)
