# Cost per sample of the pose estimator; never run by ctest. The recorded plant is tt::dynamics (the
# benchmark links it; the estimator does not).
add_executable(bench_estimation bench_estimation.cpp)
target_link_libraries(bench_estimation PRIVATE tt::estimation tt::dynamics benchmark::benchmark)
tt_warnings(bench_estimation)
