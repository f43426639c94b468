# ttctl's DDS subcommands and tt::msgjson. Unit (no network): the JSON of every message type, ttctl's command
# lines. DDS (label dds, domains 60..69, 179): the real ttctl binary against fake planner and rig peers.
set(TT_LOCAL_PROFILE "${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml")

add_executable(tt_msgjson_test msgjson_test.cpp)
target_link_libraries(tt_msgjson_test PRIVATE tt::msgjson tt::test_samples GTest::gtest_main)
target_compile_definitions(tt_msgjson_test PRIVATE "TT_IDL_DIR=\"${TT_IDL_DIR}\"")
tt_warnings(tt_msgjson_test)
gtest_discover_tests(tt_msgjson_test PROPERTIES LABELS unit)

add_executable(tt_ttctl_cli_test cli_test.cpp)
target_link_libraries(tt_ttctl_cli_test PRIVATE tt::test_support GTest::gtest_main)
target_compile_definitions(tt_ttctl_cli_test PRIVATE "TTCTL_PATH=\"$<TARGET_FILE:ttctl>\"")
add_dependencies(tt_ttctl_cli_test ttctl)
tt_warnings(tt_ttctl_cli_test)
gtest_discover_tests(tt_ttctl_cli_test PROPERTIES LABELS unit)

add_executable(tt_ttctl_dds_test ttctl_dds_test.cpp)
target_link_libraries(tt_ttctl_dds_test PRIVATE tt::dds tt::test_support nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(tt_ttctl_dds_test PRIVATE
  "TT_LOCAL_PROFILE=\"${TT_LOCAL_PROFILE}\""
  "TTCTL_PATH=\"$<TARGET_FILE:ttctl>\"")
add_dependencies(tt_ttctl_dds_test ttctl)
tt_warnings(tt_ttctl_dds_test)

# Shared-memory files (/dev/shm/fastrtps_*) of a participant that could not delete them (a killed ttctl) are
# removed after these tests (see tests/dds/clean_shm.sh).
add_test(NAME ttctl_shm_clean
         COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 60 61 62 63 64 65 66 67 68 69 179)
set_tests_properties(ttctl_shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_ttctl_shm)
gtest_discover_tests(tt_ttctl_dds_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_ttctl_shm TIMEOUT 90)
