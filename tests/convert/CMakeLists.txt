add_executable(tt_convert_tests rig_description_test.cpp goal_test.cpp)
target_link_libraries(tt_convert_tests PRIVATE tt::convert_dynamics tt::convert_feedforward tt::convert_planning GTest::gtest_main)
tt_warnings(tt_convert_tests)
gtest_discover_tests(tt_convert_tests PROPERTIES LABELS unit)
