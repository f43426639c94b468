# tt-view tests. Unit (no network): the protocol core (tt::view).
add_executable(tt_view_protocol_test protocol_test.cpp)
target_link_libraries(tt_view_protocol_test PRIVATE tt::view nlohmann_json::nlohmann_json GTest::gtest_main)
tt_warnings(tt_view_protocol_test)
gtest_discover_tests(tt_view_protocol_test TEST_PREFIX "View." PROPERTIES LABELS unit)
