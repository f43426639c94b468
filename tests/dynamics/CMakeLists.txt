# Tests of the dynamic twin against ../shared/refdata and closed forms. Label unit; long runs also slow.
add_executable(tt_dynamics_refdata_test refdata_scenarios_test.cpp)
target_link_libraries(tt_dynamics_refdata_test PRIVATE tt::dynamics nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(tt_dynamics_refdata_test PRIVATE TT_REFDATA_DIR="${TT_REFDATA_DIR}")
tt_warnings(tt_dynamics_refdata_test)
gtest_discover_tests(tt_dynamics_refdata_test PROPERTIES LABELS unit)

add_executable(tt_dynamics_physics_test physics_test.cpp)
target_link_libraries(tt_dynamics_physics_test PRIVATE tt::dynamics GTest::gtest_main)
tt_warnings(tt_dynamics_physics_test)
gtest_discover_tests(tt_dynamics_physics_test PROPERTIES LABELS unit)

add_executable(tt_dynamics_modes_test modes_test.cpp)
target_link_libraries(tt_dynamics_modes_test PRIVATE tt::dynamics nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(tt_dynamics_modes_test PRIVATE TT_REFDATA_DIR="${TT_REFDATA_DIR}")
tt_warnings(tt_dynamics_modes_test)
gtest_discover_tests(tt_dynamics_modes_test PROPERTIES LABELS unit)

add_executable(tt_dynamics_hydraulic_test hydraulic_test.cpp)
target_link_libraries(tt_dynamics_hydraulic_test PRIVATE tt::dynamics GTest::gtest_main)
tt_warnings(tt_dynamics_hydraulic_test)
gtest_discover_tests(tt_dynamics_hydraulic_test PROPERTIES LABELS unit)

# The CLI contract of tt-twin --offline, against an independent integration in the test itself.
add_executable(tt_twin_offline_test offline_cli_test.cpp)
target_link_libraries(tt_twin_offline_test PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json GTest::gtest)
tt_warnings(tt_twin_offline_test)
add_test(NAME tt_twin_offline_cli COMMAND tt_twin_offline_test $<TARGET_FILE:tt-twin>)
set_tests_properties(tt_twin_offline_cli PROPERTIES LABELS unit)

# The compiled SUNDIALS vector and matrix kernels and the fixed-size LU (private parts of tt_dynamics) against
# SUNDIALS and Eigen.
find_package(SUNDIALS 6 REQUIRED CONFIG)
add_executable(tt_dynamics_sundials_ops_test sundials_ops_test.cpp fixed_dense_solver_test.cpp)
target_include_directories(tt_dynamics_sundials_ops_test PRIVATE ${PROJECT_SOURCE_DIR}/twin/dynamics/src)
target_link_libraries(tt_dynamics_sundials_ops_test PRIVATE tt::dynamics SUNDIALS::nvecserial_shared
                      SUNDIALS::sunmatrixdense_shared GTest::gtest_main)
tt_warnings(tt_dynamics_sundials_ops_test)
gtest_discover_tests(tt_dynamics_sundials_ops_test PROPERTIES LABELS unit)
