# tt-bridge and tt-rig-emulator. Unit (no network, no DDS): the register map, the bridge's cycle logic, the
# emulated controller. DDS (label dds, domains 100..109, Modbus ports 15030..15039 on 127.0.0.1): the
# processes with fault injection.
add_executable(tt_bridge_unit_test register_map_test.cpp bridge_core_test.cpp watches_test.cpp emulator_test.cpp)
target_link_libraries(tt_bridge_unit_test PRIVATE tt::bridge_core tt::rig_emulator_core GTest::gtest_main)
tt_warnings(tt_bridge_unit_test)
gtest_discover_tests(tt_bridge_unit_test PROPERTIES LABELS unit)

# DDS: the processes with fault injection and a fake command writer.
add_executable(tt_bridge_process_test process_test.cpp)
target_link_libraries(tt_bridge_process_test PRIVATE tt::dds tt::test_support GTest::gtest_main)
target_compile_definitions(tt_bridge_process_test PRIVATE
  "TT_LOCAL_PROFILE=\"${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml\""
  "TT_RIG_EMULATOR=\"$<TARGET_FILE:tt-rig-emulator>\""
  "TT_BRIDGE=\"$<TARGET_FILE:tt-bridge>\""
  "TT_TEST_LOG_DIR=\"${CMAKE_CURRENT_BINARY_DIR}\"")
add_dependencies(tt_bridge_process_test tt-rig-emulator tt-bridge)
tt_warnings(tt_bridge_process_test)
add_test(NAME bridge_shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 100 101 102 103 104 105 106 107 108 109
         140 141 142 143 144 145 146 147 148 149)
set_tests_properties(bridge_shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_bridge_shm)
gtest_discover_tests(tt_bridge_process_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_bridge_shm TIMEOUT 60)

# The test rig's truth: tt-rig-emulator's TwinTruth against the bridge's measurement and the core's closed forms
# (dds, domain 145, Modbus port 15045).
add_executable(tt_bridge_truth_test truth_test.cpp)
target_link_libraries(tt_bridge_truth_test PRIVATE tt::dds tt::core tt::test_support spdlog::spdlog GTest::gtest_main)
target_compile_definitions(tt_bridge_truth_test PRIVATE
  "TT_LOCAL_PROFILE=\"${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml\""
  "TT_RIG_EMULATOR=\"$<TARGET_FILE:tt-rig-emulator>\""
  "TT_BRIDGE=\"$<TARGET_FILE:tt-bridge>\""
  "TT_TEST_LOG_DIR=\"${CMAKE_CURRENT_BINARY_DIR}\"")
add_dependencies(tt_bridge_truth_test tt-rig-emulator tt-bridge)
tt_warnings(tt_bridge_truth_test)
gtest_discover_tests(tt_bridge_truth_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_bridge_shm TIMEOUT 60)

# The swap: both deployments, eq. 31 through each; truth against truth, estimate against estimate, each path
# against its own truth (dds, slow).
add_executable(tt_bridge_swap_test swap_test.cpp)
target_link_libraries(tt_bridge_swap_test PRIVATE tt::dds tt::core tt::mission_scorecard tt::test_support nlohmann_json::nlohmann_json
                      GTest::gtest_main)
target_compile_definitions(tt_bridge_swap_test PRIVATE
  "TT_LOCAL_PROFILE=\"${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml\""
  "TT_DEPLOYMENTS=\"${PROJECT_SOURCE_DIR}/deploy/deployments\""
  "TT_BIN_DIR=\"$<TARGET_FILE_DIR:tt-bridge>\""
  "TTCTL_PATH=\"$<TARGET_FILE:ttctl>\""
  "TT_RIG_EMULATOR=\"$<TARGET_FILE:tt-rig-emulator>\""
  "TT_BRIDGE=\"$<TARGET_FILE:tt-bridge>\""
  "TT_TEST_LOG_DIR=\"${CMAKE_CURRENT_BINARY_DIR}\"")
add_dependencies(tt_bridge_swap_test tt-rig-emulator tt-bridge tt-twin tt-ik tt-planner ttctl)
tt_warnings(tt_bridge_swap_test)
# The file comparison is a unit test. The goal tests all use bridge.json's Modbus port 15021, hence the lock;
# they are listed one by one (not discovered) so that they carry two labels.
add_test(NAME Swap.BridgeDeploymentDiffersFromTheTwinOnlyInItsRigSection
         COMMAND tt_bridge_swap_test --gtest_filter=Swap.BridgeDeploymentDiffersFromTheTwinOnlyInItsRigSection)
set_tests_properties(Swap.BridgeDeploymentDiffersFromTheTwinOnlyInItsRigSection PROPERTIES LABELS unit)
foreach(swap_test Eq31BothPathsTrackTheSamePathAndAgree
                  EmulatorKilledMidGoalAbortsTheGoalAndANewGoalSucceedsAfterReset
                  SpringBrokenMidGoalFaultsTheBridgeWhileMovingAndAbortsTheGoal)
  add_test(NAME Swap.${swap_test} COMMAND tt_bridge_swap_test --gtest_filter=Swap.${swap_test})
  set_tests_properties(Swap.${swap_test} PROPERTIES LABELS "dds;slow" FIXTURES_REQUIRED tt_bridge_shm TIMEOUT 120
                       RESOURCE_LOCK tt_bridge_port_15021)
endforeach()

# Command lines (unit: the processes refuse bad options before any network or DDS entity exists).
add_executable(tt_bridge_cli_test cli_test.cpp)
target_link_libraries(tt_bridge_cli_test PRIVATE tt::test_support GTest::gtest_main)
target_compile_definitions(tt_bridge_cli_test PRIVATE
  "TT_RIG_EMULATOR=\"$<TARGET_FILE:tt-rig-emulator>\""
  "TT_BRIDGE=\"$<TARGET_FILE:tt-bridge>\""
  "TT_TEST_LOG_DIR=\"${CMAKE_CURRENT_BINARY_DIR}\"")
add_dependencies(tt_bridge_cli_test tt-rig-emulator tt-bridge)
tt_warnings(tt_bridge_cli_test)
gtest_discover_tests(tt_bridge_cli_test PROPERTIES LABELS unit)
