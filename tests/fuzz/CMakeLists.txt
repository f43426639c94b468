# The sanitized build of the parsers: a project of its own, built by tests/fuzz/fuzz_tests.cmake through
# ExternalProject with clang++ (libFuzzer is clang's; the main build may well be g++). It compiles the parsers'
# sources once, -O1 with AddressSanitizer, UBSan and libFuzzer's coverage, and links them into
#  - one libFuzzer target per parser (the harnesses live next to their parsers, in fuzz/ folders), and
#  - their unit tests (tests/core, tests/launch, tests/dynamics, the register map's), registered here with
#    ctest label `sanitize`: the main build's ctest entry `sanitize.unit_tests` runs them.
# A fuzzed input or a unit test that reads out of bounds, leaks or hits undefined behaviour aborts.
cmake_minimum_required(VERSION 3.22)
project(tt_parser_fuzz LANGUAGES CXX)

set(TT_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." CACHE PATH "the project's source tree")
set(TT_REFDATA_DIR "${TT_SOURCE_DIR}/../shared/refdata" CACHE PATH "reference cases")
set(src "${TT_SOURCE_DIR}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(SUNDIALS 6 REQUIRED CONFIG)
find_package(GTest REQUIRED)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# -O1 keeps the build and the unit tests cheap under the sanitizers; no recovery, so any report fails.
add_compile_options(-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all)
add_link_options(-fsanitize=address,undefined)
set(tt_fuzz_coverage -fsanitize=fuzzer-no-link)

function(tt_sanitized_library name)
  add_library(${name} STATIC ${ARGN})
  target_compile_options(${name} PRIVATE ${tt_fuzz_coverage})
endfunction()

tt_sanitized_library(san_core
  ${src}/twin/core/src/actuator.cpp ${src}/twin/core/src/mechanism.cpp ${src}/twin/core/src/mechanism_file.cpp
  ${src}/twin/core/src/kinematics.cpp ${src}/twin/core/src/statics.cpp ${src}/twin/core/src/limits.cpp
  ${src}/twin/core/src/workspace.cpp ${src}/twin/core/src/trajectory.cpp)
target_include_directories(san_core PUBLIC ${src}/twin/core/include)
target_link_libraries(san_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)

tt_sanitized_library(san_launch ${src}/deploy/launcher/src/deployment.cpp ${src}/deploy/launcher/src/installation.cpp)
target_include_directories(san_launch PUBLIC ${src}/deploy/launcher/include)
target_link_libraries(san_launch PUBLIC nlohmann_json::nlohmann_json tinyxml2::tinyxml2)

tt_sanitized_library(san_dynamics
  ${src}/twin/dynamics/src/model.cpp ${src}/twin/dynamics/src/dynamics.cpp ${src}/twin/dynamics/src/simulator.cpp
  ${src}/twin/dynamics/src/fixed_dense_solver.cpp ${src}/twin/dynamics/src/compiled_sundials_ops.cpp
  ${src}/twin/dynamics/src/scenario.cpp)
set_source_files_properties(${src}/twin/dynamics/src/compiled_sundials_ops.cpp PROPERTIES COMPILE_OPTIONS
                            -ffp-contract=off)
target_include_directories(san_dynamics PUBLIC ${src}/twin/dynamics/include)
target_link_libraries(san_dynamics PUBLIC san_core nlohmann_json::nlohmann_json SUNDIALS::cvode_shared
                      SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)

tt_sanitized_library(san_modbus_map ${src}/services/bridge/modbus_map/src/register_map.cpp)
target_include_directories(san_modbus_map PUBLIC ${src}/services/bridge/modbus_map/include)
target_link_libraries(san_modbus_map PUBLIC spdlog::spdlog)

tt_sanitized_library(san_ttctl_kinematics ${src}/clients/ttctl/kinematics.cpp)
target_include_directories(san_ttctl_kinematics PUBLIC ${src}/clients/ttctl)
target_link_libraries(san_ttctl_kinematics PUBLIC san_core spdlog::spdlog)

# The harnesses.
function(tt_fuzzer name source)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE TT_SOURCE_DIR="${src}")
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()
tt_fuzzer(tt_mechanism_fuzz ${src}/twin/core/fuzz/mechanism_fuzz.cpp san_core)
tt_fuzzer(tt_launch_files_fuzz ${src}/deploy/launcher/fuzz/launch_files_fuzz.cpp san_launch)
tt_fuzzer(tt_scenario_fuzz ${src}/twin/dynamics/fuzz/scenario_fuzz.cpp san_dynamics)
tt_fuzzer(tt_kinematics_line_fuzz ${src}/clients/ttctl/fuzz/kinematics_line_fuzz.cpp san_ttctl_kinematics)
tt_fuzzer(tt_modbus_reply_fuzz ${src}/services/bridge/fuzz/modbus_reply_fuzz.cpp san_modbus_map)

# The unit tests of the same libraries, sanitized. Their wall-clock-free, process-free part only: the tests
# that start the built executables (ttctl, tt-twin, tt-launch) stay in the main build.
enable_testing()
function(tt_sanitized_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;LIBS")
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE ${arg_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TT_REFDATA_DIR="${TT_REFDATA_DIR}" TT_SOURCE_DIR="${src}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS sanitize
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1")
endfunction()
set(core_tests mechanism kinematics statics statics_jacobian workspace)
list(TRANSFORM core_tests PREPEND ${src}/tests/core/)
list(TRANSFORM core_tests APPEND _test.cpp)
tt_sanitized_test(san_core_tests SOURCES ${core_tests} LIBS san_core)
tt_sanitized_test(san_launch_tests SOURCES ${src}/tests/launch/deployment_test.cpp
                  ${src}/tests/launch/installation_test.cpp LIBS san_launch)
tt_sanitized_test(san_modbus_map_tests SOURCES ${src}/tests/bridge/register_map_test.cpp LIBS san_modbus_map)
tt_sanitized_test(san_dynamics_tests SOURCES ${src}/tests/dynamics/physics_test.cpp
                  ${src}/tests/dynamics/hydraulic_test.cpp LIBS san_dynamics)
