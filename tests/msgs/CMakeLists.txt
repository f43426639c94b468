# CDR round trip of every generated message type (no network).
add_library(tt_test_samples INTERFACE)
add_library(tt::test_samples ALIAS tt_test_samples)
target_include_directories(tt_test_samples INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(tt_test_samples INTERFACE tt::msgs)

add_executable(tt_msgs_test cdr_roundtrip_test.cpp)
target_link_libraries(tt_msgs_test PRIVATE tt::test_samples GTest::gtest_main)
tt_warnings(tt_msgs_test)
gtest_discover_tests(tt_msgs_test PROPERTIES LABELS unit)
