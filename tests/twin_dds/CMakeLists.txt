# tt-twin as a process (label dds, each test its own domain id, 70..79): started by the test in sim time with the
# `local` profile, driven with ActuatorCommands and RigControls; its RigState and TwinTruth checked against an
# offline tt::dynamics run and the rig's safety rules.
set(TT_LOCAL_PROFILE "${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml")

add_executable(tt_twin_process_test twin_process_test.cpp)
target_link_libraries(tt_twin_process_test PRIVATE tt::dds tt::convert tt::dynamics tt::test_support GTest::gtest_main)
target_compile_definitions(tt_twin_process_test PRIVATE
  "TT_LOCAL_PROFILE=\"${TT_LOCAL_PROFILE}\""
  "TT_TWIN_EXECUTABLE=\"$<TARGET_FILE:tt-twin>\"")
add_dependencies(tt_twin_process_test tt-twin)
tt_warnings(tt_twin_process_test)

# The shared-memory files the tests' participants leave (see tests/dds/clean_shm.sh), removed after them.
add_test(NAME twin_dds_shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 70 71 72 73 74 75 76 77 78 79)
set_tests_properties(twin_dds_shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_twin_dds_shm)
gtest_discover_tests(tt_twin_process_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_twin_dds_shm TIMEOUT 90)

# tt-twin in wall-clock time following a late command stream as tt-bridge does (label dds, domain 180).
add_executable(tt_twin_wall_follow_test twin_wall_follow_test.cpp)
target_link_libraries(tt_twin_wall_follow_test PRIVATE tt::dds tt::convert tt::test_support GTest::gtest_main)
target_compile_definitions(tt_twin_wall_follow_test PRIVATE
  "TT_LOCAL_PROFILE=\"${TT_LOCAL_PROFILE}\""
  "TT_TWIN_EXECUTABLE=\"$<TARGET_FILE:tt-twin>\"")
add_dependencies(tt_twin_wall_follow_test tt-twin)
tt_warnings(tt_twin_wall_follow_test)
add_test(NAME twin_wall_shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 180)
set_tests_properties(twin_wall_shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_twin_wall_shm)
gtest_discover_tests(tt_twin_wall_follow_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_twin_wall_shm TIMEOUT 60)
