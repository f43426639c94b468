# Issue 7: the multihost profile across three network namespaces (needs root and `ip netns`; skipped with a
# message otherwise). The script makes and removes its namespaces itself; see multihost_test.sh.
add_test(NAME multihost.Eq31AcrossHostsSurvivesACutLink
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.sh $<TARGET_FILE_DIR:tt-launch> ${PROJECT_SOURCE_DIR})
set_tests_properties(multihost.Eq31AcrossHostsSurvivesACutLink PROPERTIES
                     LABELS "dds;slow" TIMEOUT 180 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
