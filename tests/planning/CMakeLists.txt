add_executable(tt_planning_tests path_test.cpp path_check_test.cpp goal_runner_test.cpp)
target_link_libraries(tt_planning_tests PRIVATE tt::planning GTest::gtest_main)
tt_warnings(tt_planning_tests)
gtest_discover_tests(tt_planning_tests PROPERTIES LABELS unit)
