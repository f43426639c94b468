# Dynamic feed-forward along a prescribed centroid path (PHYSICS.md §5). Pure C++/Eigen on top of the core;
# no SUNDIALS, no DDS: the IK service wraps it.
add_library(tt_feedforward
  src/feedforward.cpp
  src/hermite.cpp
  src/periodic.cpp)
add_library(tt::feedforward ALIAS tt_feedforward)
target_include_directories(tt_feedforward PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(tt_feedforward
  PUBLIC tt::core Eigen3::Eigen
  PRIVATE spdlog::spdlog)
target_compile_features(tt_feedforward PUBLIC cxx_std_20)
tt_warnings(tt_feedforward)
set_target_properties(tt_feedforward PROPERTIES POSITION_INDEPENDENT_CODE ON)
