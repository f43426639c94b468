# tt-view tests. Unit (no network): the protocol core (tt::view).
add_executable(tt_view_protocol_test protocol_test.cpp)
target_link_libraries(tt_view_protocol_test PRIVATE tt::view nlohmann_json::nlohmann_json GTest::gtest_main)
tt_warnings(tt_view_protocol_test)
gtest_discover_tests(tt_view_protocol_test TEST_PREFIX "View." PROPERTIES LABELS unit)

# tt-view beside the live loop (label dds; domains 220..223, TCP ports 18765..18768 on 127.0.0.1, and 19767 for
# the page test's Chromium DevTools): a Foxglove client (tests/view/js, npm packages installed by
# deploy/setup.sh) against `ttctl echo`, bad client messages, an e-stop through --allow-control, and the page in
# headless Chromium. Each entry is one tt-launch run of tests/view/view_test.sh; measured here (load 4-9): 4-6 s
# each, the page 11-15 s.
set(_tt_view_cases "client:220:18765" "abuse:221:18766" "page:222:18767" "control:223:18768")
set(_tt_view_domains "")
foreach(_case IN LISTS _tt_view_cases)
  string(REPLACE ":" ";" _parts "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _domain)
  list(GET _parts 2 _port)
  list(APPEND _tt_view_domains ${_domain})
  add_test(NAME View.live.${_name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/view_test.sh ${_name} $<TARGET_FILE_DIR:tt-view>
                   ${PROJECT_SOURCE_DIR} ${_domain} ${_port} ${CMAKE_CURRENT_BINARY_DIR}/output/${_name})
  set_tests_properties(View.live.${_name} PROPERTIES LABELS dds TIMEOUT 60 FIXTURES_REQUIRED tt_view_shm)
  tt_allow_skip(View.live.${_name})
endforeach()
add_test(NAME View.shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" ${_tt_view_domains})
set_tests_properties(View.shm_clean PROPERTIES LABELS dds FIXTURES_CLEANUP tt_view_shm)
