# End-to-end tests through the real processes (label dds; DDS domains 90..99).
set(TT_E2E_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/output")
file(MAKE_DIRECTORY "${TT_E2E_OUTPUT_DIR}")

add_executable(tt_e2e_loop_test loop_test.cpp)
target_link_libraries(tt_e2e_loop_test PRIVATE tt::dds tt::test_support GTest::gtest_main)
target_compile_definitions(tt_e2e_loop_test PRIVATE
  "TT_LOCAL_PROFILE=\"${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml\""
  "TT_MECHANISM_FILE=\"${PROJECT_SOURCE_DIR}/deploy/mechanism/paper_rig.json\""
  "TT_TWIN=\"$<TARGET_FILE:tt-twin>\""
  "TT_IK=\"$<TARGET_FILE:tt-ik>\""
  "TT_PLANNER=\"$<TARGET_FILE:tt-planner>\""
  "TT_TEST_OUTPUT_DIR=\"${TT_E2E_OUTPUT_DIR}\"")
add_dependencies(tt_e2e_loop_test tt-twin tt-ik tt-planner)
tt_warnings(tt_e2e_loop_test)
gtest_discover_tests(tt_e2e_loop_test PROPERTIES LABELS dds TIMEOUT 180 FIXTURES_REQUIRED tt_e2e_shm)

# Both paper trajectories through planner, IK and twin, the tracking bound asserted by tt-mission.
add_test(NAME e2e.paper_trajectories_track_within_0.1mm
         COMMAND tt-launch ${CMAKE_CURRENT_SOURCE_DIR}/paper_trajectories.json
         WORKING_DIRECTORY "${TT_E2E_OUTPUT_DIR}")
set_tests_properties(e2e.paper_trajectories_track_within_0.1mm PROPERTIES
  LABELS dds TIMEOUT 300 FIXTURES_REQUIRED tt_e2e_shm)

# The same loop with the truth stream cut: the goal succeeds, nothing is scored, and tt-mission must fail for it
# (exit 6) rather than pass --max-error on an empty set.
add_test(NAME e2e.truth_stream_cut_fails_the_mission
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/support/expect_exit.sh
                 6 "eq31: scored 0 truth samples, expected at least 450"
                 $<TARGET_FILE:tt-launch> ${CMAKE_CURRENT_SOURCE_DIR}/truth_cut.json
         WORKING_DIRECTORY "${TT_E2E_OUTPUT_DIR}")
set_tests_properties(e2e.truth_stream_cut_fails_the_mission PROPERTIES
  LABELS dds TIMEOUT 120 FIXTURES_REQUIRED tt_e2e_shm)

add_test(NAME e2e.shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 90 91 92 93 94 95)
set_tests_properties(e2e.shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_e2e_shm)
