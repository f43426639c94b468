# Benchmarks and measuring programs of the dynamic twin; never run by ctest.
add_executable(tt-hydraulic-step hydraulic_step.cpp)
target_link_libraries(tt-hydraulic-step PRIVATE tt::dynamics)
tt_warnings(tt-hydraulic-step)

add_executable(bench_dynamics bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE tt::dynamics benchmark::benchmark)
tt_warnings(bench_dynamics)
