add_executable(tt_launch_tests deployment_test.cpp)
target_link_libraries(tt_launch_tests PRIVATE tt::launch_deployment GTest::gtest_main)
tt_warnings(tt_launch_tests)
gtest_discover_tests(tt_launch_tests PROPERTIES LABELS unit)

add_test(NAME launcher.stops_all_and_reports_the_dead COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/launcher_test.sh $<TARGET_FILE:tt-launch>)
set_tests_properties(launcher.stops_all_and_reports_the_dead PROPERTIES LABELS unit TIMEOUT 120)
# Every host of the example installation (deploy/multihost/hosts.json), rendered, is a deployment tt-launch takes.
add_test(NAME launcher.runs_every_host_of_a_multihost_installation
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multihost_hosts_test.sh $<TARGET_FILE:tt-launch> ${PROJECT_SOURCE_DIR})
set_tests_properties(launcher.runs_every_host_of_a_multihost_installation PROPERTIES LABELS unit TIMEOUT 60)
