# Issue 7: the multihost profile across three network namespaces (needs root and `ip netns`; fails naming what
# is missing otherwise, skips under TT_ALLOW_SKIP). The script makes and removes its namespaces itself; see
# multihost_test.sh.
add_test(NAME multihost.Eq31AcrossHostsSurvivesACutLink
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.sh $<TARGET_FILE_DIR:tt-launch> ${PROJECT_SOURCE_DIR})
set_tests_properties(multihost.Eq31AcrossHostsSurvivesACutLink PROPERTIES
                     LABELS "dds;slow" TIMEOUT 180 RUN_SERIAL TRUE)
tt_allow_skip(multihost.Eq31AcrossHostsSurvivesACutLink)
