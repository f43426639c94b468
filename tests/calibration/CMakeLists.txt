# tt::calibration against runs of the twin rig (tt::twin_rig, sim time, sensor noise on) whose true parameters
# differ from the nominal ones: the oracle is the true model the data came from. Label unit (no DDS); the
# identification simulates the recording a hundred-odd times, so also slow.
add_executable(tt_calibration_test calibration_test.cpp)
target_link_libraries(tt_calibration_test PRIVATE tt::calibration tt::twin_rig GTest::gtest_main)
tt_warnings(tt_calibration_test)
gtest_discover_tests(tt_calibration_test PROPERTIES LABELS "unit;slow" DISCOVERY_TIMEOUT 30 TIMEOUT 900)
