# tt_dynamics: the twin's equations of motion (PHYSICS.md §5) and their CVODE integration.
# SUNDIALS is a private detail: the public interface is Eigen and tt::core only.
find_package(SUNDIALS 6 REQUIRED CONFIG)

add_library(tt_dynamics
  src/model.cpp
  src/dynamics.cpp
  src/simulator.cpp
  src/fixed_dense_solver.cpp
  src/compiled_sundials_ops.cpp)
add_library(tt::dynamics ALIAS tt_dynamics)
target_include_directories(tt_dynamics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(tt_dynamics PUBLIC cxx_std_20)
target_link_libraries(tt_dynamics
  PUBLIC tt::core Eigen3::Eigen
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunlinsoldense_shared)
set_target_properties(tt_dynamics PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The compiled vector kernels round exactly as SUNDIALS' own (src/compiled_sundials_ops.hpp): no contraction of
# a * x + b * y into a fused multiply-add, whatever -march a build adds.
set_source_files_properties(src/compiled_sundials_ops.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
tt_warnings(tt_dynamics)

# tt_scenario: the offline scenario file (JSON, twin/dynamics/README.md) -> Model, initial State, commands.
# Its own target so that tt_dynamics stays free of a JSON dependency.
add_library(tt_scenario src/scenario.cpp)
add_library(tt::scenario ALIAS tt_scenario)
target_include_directories(tt_scenario PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(tt_scenario
  PUBLIC tt::dynamics
  PRIVATE nlohmann_json::nlohmann_json)
tt_warnings(tt_scenario)
