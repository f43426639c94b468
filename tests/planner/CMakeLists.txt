# tt-planner as a real process (label dds, domains 171..175, 177, 178): its gate on the IK service. The test plays the rig
# (RigDescription, RigState) and, in some tests, tt-ik's Health; the others run the real tt-ik.
add_executable(tt_planner_process_test planner_process_test.cpp)
target_link_libraries(tt_planner_process_test PRIVATE tt::dds tt::convert_dynamics tt::test_support GTest::gtest_main)
target_compile_definitions(tt_planner_process_test PRIVATE
  "TT_LOCAL_PROFILE=\"${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml\""
  "TT_PLANNER=\"$<TARGET_FILE:tt-planner>\""
  "TT_IK=\"$<TARGET_FILE:tt-ik>\"")
add_dependencies(tt_planner_process_test tt-planner tt-ik)
tt_warnings(tt_planner_process_test)

add_test(NAME planner_shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 171 172 173 174 175 177 178)
set_tests_properties(planner_shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_planner_shm)
gtest_discover_tests(tt_planner_process_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_planner_shm TIMEOUT 90)
