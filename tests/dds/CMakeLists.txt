# tt::dds tests. Unit (no network): options, clocks, wait loop. DDS (label dds, each test its own domain id,
# 41..49): in-process QoS checks against the `local` profile and two-process exchanges of every topic type.
set(TT_LOCAL_PROFILE "${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml")

add_executable(tt_dds_unit_test unit_test.cpp)
target_link_libraries(tt_dds_unit_test PRIVATE tt::dds GTest::gtest_main)
tt_warnings(tt_dds_unit_test)
gtest_discover_tests(tt_dds_unit_test PROPERTIES LABELS unit)

# The far end of the process tests (not a test itself).
add_executable(tt_dds_test_peer peer.cpp)
target_link_libraries(tt_dds_test_peer PRIVATE tt::dds tt::test_samples)
tt_warnings(tt_dds_test_peer)

add_executable(tt_dds_profile_test profile_test.cpp)
target_link_libraries(tt_dds_profile_test PRIVATE tt::dds tt::test_samples GTest::gtest_main)
target_compile_definitions(tt_dds_profile_test PRIVATE "TT_LOCAL_PROFILE=\"${TT_LOCAL_PROFILE}\"")
tt_warnings(tt_dds_profile_test)

add_executable(tt_dds_process_test process_test.cpp)
target_link_libraries(tt_dds_process_test PRIVATE tt::dds tt::test_support GTest::gtest_main)
target_compile_definitions(tt_dds_process_test PRIVATE
  "TT_LOCAL_PROFILE=\"${TT_LOCAL_PROFILE}\""
  "TT_DDS_TEST_PEER=\"$<TARGET_FILE:tt_dds_test_peer>\"")
add_dependencies(tt_dds_process_test tt_dds_test_peer)
tt_warnings(tt_dds_process_test)

# Shared-memory files (/dev/shm/fastrtps_*) the DDS tests leave (a SIGKILLed peer cannot remove its own) are
# removed after them: `fastdds shm clean`, plus port files of our domains that no live process maps.
add_test(NAME dds_shm_clean COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/clean_shm.sh" 41 42 43 44 45 46 47 48 49)
set_tests_properties(dds_shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_dds_shm)

gtest_discover_tests(tt_dds_profile_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_dds_shm TIMEOUT 60)
gtest_discover_tests(tt_dds_process_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_dds_shm TIMEOUT 90)
