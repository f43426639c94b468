add_test(NAME launcher.stops_all_and_reports_the_dead COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/launcher_test.sh $<TARGET_FILE:tt-launch>)
set_tests_properties(launcher.stops_all_and_reports_the_dead PROPERTIES LABELS unit TIMEOUT 120)
