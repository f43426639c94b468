# Unit tests of the pose estimator (label unit; no DDS). The oracle is tt::dynamics' CVODE twin driven by
# tt::feedforward: the test links them, the estimator does not.
add_executable(tt_estimation_test pose_estimator_test.cpp)
target_link_libraries(tt_estimation_test PRIVATE tt::estimation tt::dynamics tt::feedforward GTest::gtest_main)
tt_warnings(tt_estimation_test)
gtest_discover_tests(tt_estimation_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)

# The estimate tt-bridge publishes: BridgeCore against tt-rig-emulator's Controller, no network.
if(TARGET tt::bridge_core AND TARGET tt::rig_emulator_core)
  add_executable(tt_estimation_bridge_test bridge_path_test.cpp)
  target_link_libraries(tt_estimation_bridge_test PRIVATE tt::bridge_core tt::rig_emulator_core tt::feedforward
                        GTest::gtest_main)
  tt_warnings(tt_estimation_bridge_test)
  gtest_discover_tests(tt_estimation_bridge_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
endif()
