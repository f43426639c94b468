add_executable(tt_mission_scorecard_test scorecard_test.cpp)
target_link_libraries(tt_mission_scorecard_test PRIVATE tt::mission_scorecard GTest::gtest_main)
tt_warnings(tt_mission_scorecard_test)
gtest_discover_tests(tt_mission_scorecard_test PROPERTIES LABELS unit)

# tt-mission as a process in the real loop, wall time (label dds, domains 176, 177).
set(TT_MISSION_TEST_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/output")
file(MAKE_DIRECTORY "${TT_MISSION_TEST_OUTPUT_DIR}")
add_executable(tt_mission_process_test mission_process_test.cpp)
target_link_libraries(tt_mission_process_test PRIVATE tt::dds tt::test_support GTest::gtest_main)
target_compile_definitions(tt_mission_process_test PRIVATE
  "TT_LOCAL_PROFILE=\"${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml\""
  "TT_MECHANISM_FILE=\"${PROJECT_SOURCE_DIR}/deploy/mechanism/paper_rig.json\""
  "TT_TWIN=\"$<TARGET_FILE:tt-twin>\""
  "TT_IK=\"$<TARGET_FILE:tt-ik>\""
  "TT_PLANNER=\"$<TARGET_FILE:tt-planner>\""
  "TT_MISSION=\"$<TARGET_FILE:tt-mission>\""
  "TT_TEST_OUTPUT_DIR=\"${TT_MISSION_TEST_OUTPUT_DIR}\"")
add_dependencies(tt_mission_process_test tt-twin tt-ik tt-planner tt-mission)
tt_warnings(tt_mission_process_test)
add_test(NAME mission_shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 176 177)
set_tests_properties(mission_shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_mission_shm)
gtest_discover_tests(tt_mission_process_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_mission_shm TIMEOUT 200)
