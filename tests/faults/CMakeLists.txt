# The fault matrix of the loop's processes (issue 12 item 7): tt-planner, tt-ik and tt-twin SIGKILLed and
# SIGSTOPped for 1 s mid-goal, in the main job's sim-time loop, and tt-bridge and tt-rig-emulator on the
# hardware path in wall time (label dds, domains 210..219, Modbus ports 15050..15053).
set(TT_FAULTS_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/output")
file(MAKE_DIRECTORY "${TT_FAULTS_OUTPUT_DIR}")
add_executable(tt_fault_matrix_test fault_matrix_test.cpp)
target_link_libraries(tt_fault_matrix_test PRIVATE tt::dds tt::test_support GTest::gtest_main)
target_compile_definitions(tt_fault_matrix_test PRIVATE
  "TT_LOCAL_PROFILE=\"${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml\""
  "TT_MECHANISM_FILE=\"${PROJECT_SOURCE_DIR}/deploy/mechanism/paper_rig.json\""
  "TT_TWIN=\"$<TARGET_FILE:tt-twin>\""
  "TT_IK=\"$<TARGET_FILE:tt-ik>\""
  "TT_PLANNER=\"$<TARGET_FILE:tt-planner>\""
  "TT_BRIDGE=\"$<TARGET_FILE:tt-bridge>\""
  "TT_RIG_EMULATOR=\"$<TARGET_FILE:tt-rig-emulator>\""
  "TT_TEST_OUTPUT_DIR=\"${TT_FAULTS_OUTPUT_DIR}\"")
add_dependencies(tt_fault_matrix_test tt-twin tt-ik tt-planner tt-bridge tt-rig-emulator)
tt_warnings(tt_fault_matrix_test)
add_test(NAME faults_shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 210 211 212 213 214 215 216 217 218 219)
set_tests_properties(faults_shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_faults_shm)
gtest_discover_tests(tt_fault_matrix_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_faults_shm TIMEOUT 120)
