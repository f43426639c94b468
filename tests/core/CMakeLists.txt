# Unit tests of the kinematics core (label unit): one executable per algorithm, against refdata/ and
# closed forms. The refdata path and the source tree are compile definitions.
function(tt_core_test concept)
  set(name tt_core_${concept}_test)
  add_executable(${name} ${concept}_test.cpp)
  target_link_libraries(${name} PRIVATE tt::core nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TT_REFDATA_DIR="${TT_REFDATA_DIR}" TT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  tt_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
endfunction()

tt_core_test(mechanism)
tt_core_test(actuator)
tt_core_test(kinematics)
tt_core_test(statics)
tt_core_test(statics_jacobian)
tt_core_test(workspace)

# The real ttctl binary, driven through pipes.
tt_core_test(ttctl_kinematics)
target_compile_definitions(tt_core_ttctl_kinematics_test PRIVATE TTCTL_PATH="$<TARGET_FILE:ttctl>")
add_dependencies(tt_core_ttctl_kinematics_test ttctl)
tt_core_test(rest)
