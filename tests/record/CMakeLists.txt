# tt-record / tt-replay / tt::mcap tests. Unit (no network): the MCAP library, schemas, stamps, replay plan.
# DDS (labels dds, replay; domains 50..55 and 187, the recorder made to lose): a fake publisher of every type recorded by tt-record, checked with
# the independent Node reader (tests/record/js, installed by deploy/setup.sh) and replayed back by tt-replay.
set(TT_LOCAL_PROFILE "${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml")
find_program(TT_NODE_EXE node DOC "Node.js, for the independent MCAP reader of the record tests")
if(NOT TT_NODE_EXE)
  message(STATUS "node not found: the record tests skip the independent-reader check")
  set(TT_NODE_EXE "")
endif()

add_executable(tt_mcap_test mcap_test.cpp)
target_link_libraries(tt_mcap_test PRIVATE tt::mcap tt::recording tt::replay_plan tt::test_samples GTest::gtest_main)
tt_warnings(tt_mcap_test)
gtest_discover_tests(tt_mcap_test PROPERTIES LABELS unit)

add_executable(tt_record_test record_test.cpp)
target_sources(tt_record_test PRIVATE process.hpp work_dir.hpp)
target_link_libraries(tt_record_test PRIVATE tt::mcap tt::recording tt::dds tt::test_samples tt::test_support
                      nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(tt_record_test PRIVATE
  "TT_LOCAL_PROFILE=\"${TT_LOCAL_PROFILE}\""
  "TT_RECORD_EXE=\"$<TARGET_FILE:tt-record>\""
  "TT_REPLAY_EXE=\"$<TARGET_FILE:tt-replay>\""
  "TT_NODE=\"${TT_NODE_EXE}\""
  "TT_RECORD_JS_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/js\"")
add_dependencies(tt_record_test tt-record tt-replay)
tt_warnings(tt_record_test)

add_test(NAME record_shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 50 51 52 53 54 55 187)
set_tests_properties(record_shm_clean PROPERTIES LABELS "dds;replay" FIXTURES_CLEANUP tt_record_shm)
# One ctest entry for the binary's tests that share one recording (made once, in SetUpTestSuite) and its
# domains, so they must not run as parallel processes. Measured here: 16-21 s at load 8-10 (the sim-time replay
# waits for an acknowledgment per sample, up to one 100 ms heartbeat period of the local profile; the loss test
# RecordLoss takes about 3 s of it); the timeout is for a hang.
# The independent Node reader's check is an entry of its own (with a recording of its own), so that a skip of
# it (TT_ALLOW_SKIP only) is reported as a skip and not inside a pass.
set(_tt_node_check Recording.TheIndependentReaderDecodesEveryPublishedValue)
add_test(NAME record_replay COMMAND tt_record_test --gtest_filter=-${_tt_node_check})
add_test(NAME record_replay.independent_node_reader COMMAND tt_record_test --gtest_filter=${_tt_node_check})
set_tests_properties(record_replay record_replay.independent_node_reader PROPERTIES
                     LABELS "dds;replay" FIXTURES_REQUIRED tt_record_shm TIMEOUT 60 RESOURCE_LOCK tt_record_domains)
tt_allow_skip(record_replay.independent_node_reader REGEX "\\[  SKIPPED \\]")

# Replay regression tests (label replay; domains 56..58): tests/record/data/loop_eq32.mcap, a recording of the
# sim-time loop made by tests/record/rerecord.sh, replayed into tt-ik and into tt-twin and compared with what
# they published when it was recorded.
add_executable(tt_replay_regression_test replay_regression_test.cpp)
target_sources(tt_replay_regression_test PRIVATE replay_compare.hpp work_dir.hpp)
target_link_libraries(tt_replay_regression_test PRIVATE tt::mcap tt::dds tt::msgs tt::test_samples tt::test_support
                      nlohmann_json::nlohmann_json spdlog::spdlog GTest::gtest_main)
target_compile_definitions(tt_replay_regression_test PRIVATE
  "TT_LOCAL_PROFILE=\"${TT_LOCAL_PROFILE}\""
  "TT_MECHANISM_FILE=\"${PROJECT_SOURCE_DIR}/deploy/mechanism/paper_rig.json\""
  "TT_RECORD_DATA_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/data\""
  "TT_REPLAY_EXE=\"$<TARGET_FILE:tt-replay>\""
  "TT_TWIN=\"$<TARGET_FILE:tt-twin>\""
  "TT_IK=\"$<TARGET_FILE:tt-ik>\"")
add_dependencies(tt_replay_regression_test tt-replay tt-twin tt-ik)
tt_warnings(tt_replay_regression_test)
add_test(NAME replay_shm_clean COMMAND bash "${PROJECT_SOURCE_DIR}/tests/dds/clean_shm.sh" 56 57 58)
set_tests_properties(replay_shm_clean PROPERTIES LABELS "dds;replay" FIXTURES_CLEANUP tt_replay_shm)
# One ctest entry: the twin runs reuse their domains one after another. Measured here: 6 s.
add_test(NAME replay_regression COMMAND tt_replay_regression_test)
set_tests_properties(replay_regression PROPERTIES LABELS "dds;replay" FIXTURES_REQUIRED tt_replay_shm TIMEOUT 90)
