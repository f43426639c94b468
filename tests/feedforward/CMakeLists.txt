# Unit tests of the dynamic feed-forward (label unit; no DDS, no SUNDIALS).
function(tt_feedforward_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE tt::feedforward GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE TT_REFDATA_DIR="${TT_REFDATA_DIR}")
  tt_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
endfunction()

tt_feedforward_test(feedforward_test)
tt_feedforward_test(periodic_test)
tt_feedforward_test(tracking_test)
