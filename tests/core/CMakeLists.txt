# Unit tests of the kinematics core (label unit): one executable per algorithm, against refdata/ and
# closed forms. The refdata path and the source tree are compile definitions.
function(tt_core_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE tt::core nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TT_REFDATA_DIR="${TT_REFDATA_DIR}" TT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  tt_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
endfunction()

tt_core_test(test_mechanism)
tt_core_test(test_actuator)
tt_core_test(test_kinematics)
tt_core_test(test_statics)
tt_core_test(test_statics_jacobian)
tt_core_test(test_workspace)

# The real ttctl binary, driven through pipes.
tt_core_test(test_ttctl_kinematics)
target_compile_definitions(test_ttctl_kinematics PRIVATE TTCTL_PATH="$<TARGET_FILE:ttctl>")
add_dependencies(test_ttctl_kinematics ttctl)
tt_core_test(test_rest)
