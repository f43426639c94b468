# The rig's command follower (twin/rig_safety) against closed forms: unit, no network, no DDS.
add_executable(tt_rig_safety_test command_follower_test.cpp)
target_link_libraries(tt_rig_safety_test PRIVATE tt::rig_safety GTest::gtest_main)
tt_warnings(tt_rig_safety_test)
gtest_discover_tests(tt_rig_safety_test PROPERTIES LABELS unit)
