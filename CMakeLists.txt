cmake_minimum_required(VERSION 3.25)
project(tensegrity_twin VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Three-actuator tensegrity platform: kinematics core, dynamic twin, DDS services")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The core (mechanism, kinematics, statics, dynamics) builds without any DDS package:
# -DTT_WITH_DDS=OFF leaves out idl/, services/ and the DDS clients.
option(TT_WITH_DDS "Build the DDS types, services and clients" ON)
option(TT_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)

# Warnings are PRIVATE to each target of ours: tt_warnings(target).
function(tt_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                         -Wno-sign-conversion -Wnon-virtual-dtor -Woverloaded-virtual)
endfunction()

# Every executable lands in one folder so the launcher finds its siblings.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")

# Where the shared reference data lives (../shared/refdata beside the checkout).
set(TT_REFDATA_DIR "${PROJECT_SOURCE_DIR}/../shared/refdata" CACHE PATH "Reference cases")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)

if(CMAKE_PROJECT_NAME STREQUAL PROJECT_NAME)
  include(CTest)
endif()

add_subdirectory(twin)
if(TT_WITH_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps 2.9 REQUIRED)
  add_subdirectory(idl)
  add_subdirectory(services)
endif()
add_subdirectory(clients)
add_subdirectory(deploy)

if(CMAKE_PROJECT_NAME STREQUAL PROJECT_NAME AND BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(TT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
