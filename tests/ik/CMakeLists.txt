# tt-ik as a process (label dds, each test its own domain id, 80..89 and 170): started by the test with the `local`
# profile, fed a RigDescription and Setpoints from the test, its commands and statuses checked.
set(TT_LOCAL_PROFILE "${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml")

add_executable(tt_ik_process_test ik_process_test.cpp)
target_link_libraries(tt_ik_process_test PRIVATE tt::dds tt::convert_dynamics tt::convert_feedforward tt::convert_planning tt::feedforward tt::test_support GTest::gtest_main)
target_compile_definitions(tt_ik_process_test PRIVATE
  "TT_LOCAL_PROFILE=\"${TT_LOCAL_PROFILE}\""
  "TT_IK_EXECUTABLE=\"$<TARGET_FILE:tt-ik>\"")
add_dependencies(tt_ik_process_test tt-ik)
tt_warnings(tt_ik_process_test)

# The shared-memory files the tests' participants leave (see tests/dds/clean_shm.sh), removed after them.
add_test(NAME ik_shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 80 81 82 83 84 85 86 87 88 89 170)
set_tests_properties(ik_shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_ik_shm)
gtest_discover_tests(tt_ik_process_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_ik_shm TIMEOUT 90)
