# Unit tests of the dynamic feed-forward (label unit; no DDS).
function(tt_feedforward_test target source)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE tt::feedforward GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${target} PRIVATE TT_REFDATA_DIR="${TT_REFDATA_DIR}")
  tt_warnings(${target})
  gtest_discover_tests(${target} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
endfunction()

tt_feedforward_test(tt_feedforward_test feedforward_test.cpp)
tt_feedforward_test(tt_feedforward_periodic_test periodic_test.cpp)
# Drives an independent RK4 servo platform written in the test (servo_plant.hpp) with the commands.
tt_feedforward_test(tt_feedforward_tracking_test tracking_test.cpp)

# Driving the CVODE twin needs tt::dynamics (SUNDIALS); without it the other tests still build.
if(TARGET tt::dynamics)
  tt_feedforward_test(tt_feedforward_twin_test twin_test.cpp)
  target_link_libraries(tt_feedforward_twin_test PRIVATE tt::dynamics)
endif()
