# Google Benchmark figures for the kinematics core; built by default, never run by ctest.
add_executable(bench_kinematics bench_kinematics.cpp)
target_link_libraries(bench_kinematics PRIVATE tt::core benchmark::benchmark)
tt_warnings(bench_kinematics)
