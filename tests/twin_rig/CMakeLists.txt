# tt::twin_rig driven directly (label unit; no DDS): the oracles are offline runs of tt::dynamics' simulator on
# the same commands, closed forms of the stroke crossing and the noise statistics.
add_executable(tt_twin_rig_test twin_rig_test.cpp shadow_twin_test.cpp)
target_link_libraries(tt_twin_rig_test PRIVATE tt::twin_rig GTest::gtest_main)
tt_warnings(tt_twin_rig_test)
gtest_discover_tests(tt_twin_rig_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
