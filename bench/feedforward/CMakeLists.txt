# Google Benchmark figures for the dynamic feed-forward; built by default, never run by ctest.
add_executable(bench_feedforward bench_feedforward.cpp)
target_link_libraries(bench_feedforward PRIVATE tt::feedforward tt::ik benchmark::benchmark)
tt_warnings(bench_feedforward)
