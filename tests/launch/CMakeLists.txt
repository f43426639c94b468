add_executable(tt_launch_tests deployment_test.cpp installation_test.cpp)
target_link_libraries(tt_launch_tests PRIVATE tt::launch_deployment nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(tt_launch_tests PRIVATE TT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
tt_warnings(tt_launch_tests)
gtest_discover_tests(tt_launch_tests PROPERTIES LABELS unit)

# The rendered profile read back by Fast DDS's own XML parser; without DDS (TT_WITH_DDS=OFF) there is no such
# parser, so the test is not built at all rather than failing.
if(TT_WITH_DDS)
  add_executable(tt_launch_profile_tests profile_oracle_test.cpp)
  target_link_libraries(tt_launch_profile_tests PRIVATE tt::launch_deployment fastrtps nlohmann_json::nlohmann_json
                        GTest::gtest_main)
  target_compile_definitions(tt_launch_profile_tests PRIVATE TT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  tt_warnings(tt_launch_profile_tests)
  gtest_discover_tests(tt_launch_profile_tests PROPERTIES LABELS unit)
endif()

add_test(NAME launcher.stops_all_and_reports_the_dead COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/launcher_test.sh $<TARGET_FILE:tt-launch>)
set_tests_properties(launcher.stops_all_and_reports_the_dead PROPERTIES LABELS unit TIMEOUT 120)
# Every host of the example installation (deploy/multihost/hosts.json): tt-launch --render writes the folders
# whose deployments tt-launch takes, tt-launch --host runs (here: --dry-run) one host with its servers.
add_test(NAME launcher.runs_every_host_of_a_multihost_installation
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multihost_hosts_test.sh $<TARGET_FILE:tt-launch> ${PROJECT_SOURCE_DIR})
set_tests_properties(launcher.runs_every_host_of_a_multihost_installation PROPERTIES LABELS unit TIMEOUT 60)
