# tt::monitor's detector and thresholds (label unit, no DDS); the shadow pipeline over DDS (label dds).
add_executable(tt_monitor_test monitor_test.cpp)
target_link_libraries(tt_monitor_test PRIVATE tt::monitor tt::test_support GTest::gtest_main)
target_compile_definitions(tt_monitor_test PRIVATE "TT_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
tt_warnings(tt_monitor_test)
gtest_discover_tests(tt_monitor_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)

# The shadow pipeline on the hardware path (label dds, domains 190..199, Modbus ports 15060..15069): the
# learning case makes the thresholds file every other case reads (a CTest fixture).
set(TT_MONITOR_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/output")
file(MAKE_DIRECTORY "${TT_MONITOR_OUTPUT_DIR}")
add_executable(tt_shadow_monitor_test shadow_monitor_test.cpp)
target_link_libraries(tt_shadow_monitor_test PRIVATE tt::dds tt::monitor tt::test_support GTest::gtest_main)
target_compile_definitions(tt_shadow_monitor_test PRIVATE
  "TT_LOCAL_PROFILE=\"${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml\""
  "TT_MECHANISM_FILE=\"${PROJECT_SOURCE_DIR}/deploy/mechanism/paper_rig.json\""
  "TT_TWIN=\"$<TARGET_FILE:tt-twin>\""
  "TT_IK=\"$<TARGET_FILE:tt-ik>\""
  "TT_PLANNER=\"$<TARGET_FILE:tt-planner>\""
  "TT_BRIDGE=\"$<TARGET_FILE:tt-bridge>\""
  "TT_RIG_EMULATOR=\"$<TARGET_FILE:tt-rig-emulator>\""
  "TT_MONITOR=\"$<TARGET_FILE:tt-monitor>\""
  "TT_TEST_OUTPUT_DIR=\"${TT_MONITOR_OUTPUT_DIR}\"")
add_dependencies(tt_shadow_monitor_test tt-twin tt-ik tt-planner tt-bridge tt-rig-emulator tt-monitor)
tt_warnings(tt_shadow_monitor_test)
add_test(NAME monitor_shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 190 191 192 193 194 195 196 197 198 199)
set_tests_properties(monitor_shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_monitor_shm)
add_test(NAME ShadowMonitorLearning.LearnsThresholdsOnAHealthyRunOfThePapersTrajectories
         COMMAND tt_shadow_monitor_test --gtest_filter=ShadowMonitorLearning.*)
set_tests_properties(ShadowMonitorLearning.LearnsThresholdsOnAHealthyRunOfThePapersTrajectories PROPERTIES
  LABELS dds TIMEOUT 150 FIXTURES_SETUP tt_monitor_thresholds FIXTURES_REQUIRED tt_monitor_shm)
gtest_discover_tests(tt_shadow_monitor_test TEST_FILTER "ShadowMonitor.*"
  PROPERTIES LABELS dds TIMEOUT 120 FIXTURES_REQUIRED "tt_monitor_thresholds;tt_monitor_shm")
# The false-alarm check: a campaign's figure (bench/monitor/shadow_campaign.sh), not a CI gate while a loaded
# host still gives false alarms (bench/RESULTS.md "Shadow monitor"); tests/run.sh leaves label campaign out.
gtest_discover_tests(tt_shadow_monitor_test TEST_FILTER "ShadowMonitorHealthy.*" TEST_PREFIX "campaign."
  PROPERTIES LABELS campaign TIMEOUT 120 FIXTURES_REQUIRED "tt_monitor_thresholds;tt_monitor_shm")
