# Helpers shared by the integration tests.
add_library(tt_test_support INTERFACE)
add_library(tt::test_support ALIAS tt_test_support)
target_include_directories(tt_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
