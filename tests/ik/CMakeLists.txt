# The per-setpoint logic of tt-ik (tt::ik: state along a goal, limit checks, reporting; label unit), against the
# feed-forward tests' RK4 plant, and with SUNDIALS on the CVODE hydraulic twin over two goals and on the
# planner's eq. 31 goal (tt::planning), as the hydraulic main job runs it.
function(tt_ik_test target source)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE tt::ik GTest::gtest_main nlohmann_json::nlohmann_json)
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}/tests/feedforward")
  target_compile_definitions(${target} PRIVATE TT_REFDATA_DIR="${TT_REFDATA_DIR}")
  tt_warnings(${target})
  gtest_discover_tests(${target} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
endfunction()
tt_ik_test(tt_ik_setpoint_test setpoint_ik_test.cpp)
if(TARGET tt::dynamics)
  tt_ik_test(tt_ik_setpoint_twin_test setpoint_ik_twin_test.cpp)
  target_link_libraries(tt_ik_setpoint_twin_test PRIVATE tt::dynamics tt::planning)
endif()
if(NOT TT_WITH_DDS)
  return()
endif()

# tt-ik as a process (label dds, each test its own domain id, 80..89 and 170): started by the test with the `local`
# profile, fed a RigDescription and Setpoints from the test, its commands and statuses checked.
set(TT_LOCAL_PROFILE "${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml")

add_executable(tt_ik_process_test ik_process_test.cpp)
target_link_libraries(tt_ik_process_test PRIVATE tt::dds tt::convert_dynamics tt::convert_feedforward tt::convert_planning tt::ik tt::test_support GTest::gtest_main)
target_compile_definitions(tt_ik_process_test PRIVATE
  "TT_LOCAL_PROFILE=\"${TT_LOCAL_PROFILE}\""
  "TT_IK_EXECUTABLE=\"$<TARGET_FILE:tt-ik>\"")
add_dependencies(tt_ik_process_test tt-ik)
tt_warnings(tt_ik_process_test)

# The shared-memory files the tests' participants leave (see tests/dds/clean_shm.sh), removed after them.
add_test(NAME ik_shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 80 81 82 83 84 85 86 87 88 89 170)
set_tests_properties(ik_shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_ik_shm)
gtest_discover_tests(tt_ik_process_test PROPERTIES LABELS dds FIXTURES_REQUIRED tt_ik_shm TIMEOUT 90)
