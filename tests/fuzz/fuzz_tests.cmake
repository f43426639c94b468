# The parser fuzzers and the sanitized unit tests (tests/fuzz/CMakeLists.txt, a clang++ sub-build through
# ExternalProject), registered in this build's ctest with label slow:
#   fuzz.<parser>        each harness for TT_PARSER_FUZZ_SECONDS from its checked-in seeds (tests/fuzz/run_fuzzer.sh
#                        prints inputs tried, crashes, hangs); new inputs are kept in the build tree between runs
#   sanitize.unit_tests  the parsers' and the core's unit tests built with ASan and UBSan
# Left out, with a note, when no clang++ links -fsanitize=fuzzer (Debian: clang, libclang-rt-14-dev).
option(TT_PARSER_FUZZ "Build the parser fuzzers and the sanitized unit tests with clang++ (ctest -L slow)" ON)
set(TT_PARSER_FUZZ_SECONDS 20 CACHE STRING "How long each fuzz.<parser> ctest entry fuzzes [s]")
if(NOT TT_PARSER_FUZZ)
  return()
endif()
find_program(TT_FUZZ_CXX NAMES clang++ clang++-14 DOC "clang++ for the libFuzzer targets")
if(TT_FUZZ_CXX AND NOT TT_PARSER_FUZZ_CXX_CHECKED STREQUAL TT_FUZZ_CXX)
  set(probe_dir "${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe")
  file(MAKE_DIRECTORY "${probe_dir}")
  file(WRITE "${probe_dir}/probe.cpp"
       "#include <cstddef>\n#include <cstdint>\n"
       "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND "${TT_FUZZ_CXX}" -std=c++20 -fsanitize=fuzzer,address,undefined probe.cpp -o probe
                  WORKING_DIRECTORY "${probe_dir}" RESULT_VARIABLE probe_result OUTPUT_QUIET ERROR_QUIET)
  if(probe_result EQUAL 0)
    set(works ON)
  else()
    set(works OFF)
  endif()
  set(TT_PARSER_FUZZ_CXX_WORKS ${works} CACHE INTERNAL "TT_FUZZ_CXX links -fsanitize=fuzzer")
  set(TT_PARSER_FUZZ_CXX_CHECKED "${TT_FUZZ_CXX}" CACHE INTERNAL "the compiler TT_PARSER_FUZZ_CXX_WORKS is about")
endif()
if(NOT (TT_FUZZ_CXX AND TT_PARSER_FUZZ_CXX_WORKS))
  message(STATUS "no clang++ with -fsanitize=fuzzer (Debian: clang libclang-rt-14-dev): "
                 "the parser fuzzers and the sanitized unit tests are left out")
  return()
endif()

include(ExternalProject)
set(fuzz_bin "${CMAKE_CURRENT_BINARY_DIR}/parser-fuzz-build")
set(fuzz_args -DCMAKE_CXX_COMPILER=${TT_FUZZ_CXX} -DTT_SOURCE_DIR=${PROJECT_SOURCE_DIR}
              -DTT_REFDATA_DIR=${TT_REFDATA_DIR})
if(CMAKE_CXX_COMPILER_LAUNCHER)
  list(APPEND fuzz_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
endif()
set(fuzzers mechanism launch_files scenario kinematics_line modbus_reply)
set(byproducts san_core_tests san_launch_tests san_modbus_map_tests san_dynamics_tests)
foreach(f IN LISTS fuzzers)
  list(APPEND byproducts tt_${f}_fuzz)
endforeach()
list(TRANSFORM byproducts PREPEND "${fuzz_bin}/")
ExternalProject_Add(tt_parser_fuzz_build
  SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/fuzz"
  BINARY_DIR "${fuzz_bin}"
  CMAKE_ARGS ${fuzz_args}
  BUILD_ALWAYS ON  # the parsers' sources are not the sub-build's own: let its make decide what changed
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS ${byproducts})

# Where each harness and its seeds live (next to the parser).
set(seeds_mechanism "${PROJECT_SOURCE_DIR}/twin/core/fuzz/seeds")
set(seeds_launch_files "${PROJECT_SOURCE_DIR}/deploy/launcher/fuzz/seeds")
set(seeds_scenario "${PROJECT_SOURCE_DIR}/twin/dynamics/fuzz/seeds")
set(seeds_kinematics_line "${PROJECT_SOURCE_DIR}/clients/ttctl/fuzz/seeds")
set(seeds_modbus_reply "${PROJECT_SOURCE_DIR}/services/bridge/fuzz/seeds")
math(EXPR fuzz_timeout "${TT_PARSER_FUZZ_SECONDS} + 60")
foreach(f IN LISTS fuzzers)
  set(corpus "${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus/${f}")
  file(MAKE_DIRECTORY "${corpus}")
  add_test(NAME fuzz.${f}
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.sh" "${fuzz_bin}/tt_${f}_fuzz"
                   "${CMAKE_CURRENT_BINARY_DIR}/fuzz-artifacts/${f}/" ${TT_PARSER_FUZZ_SECONDS} "${corpus}" "${seeds_${f}}")
  set_tests_properties(fuzz.${f} PROPERTIES LABELS slow TIMEOUT ${fuzz_timeout})
endforeach()

add_test(NAME sanitize.unit_tests
         COMMAND "${CMAKE_CTEST_COMMAND}" --test-dir "${fuzz_bin}" -L sanitize --output-on-failure)
set_tests_properties(sanitize.unit_tests PROPERTIES LABELS "unit;slow" TIMEOUT 600)
