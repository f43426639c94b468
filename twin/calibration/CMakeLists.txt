# tt_calibration: identification of the rig's parameters from a recorded run (README.md is the contract).
# Pure core: tt::dynamics and Eigen; no DDS, no MCAP (clients/calibrate reads recordings).
add_library(tt_calibration src/calibration.cpp)
add_library(tt::calibration ALIAS tt_calibration)
target_sources(tt_calibration PRIVATE include/tt/calibration/calibration.hpp)
target_include_directories(tt_calibration PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(tt_calibration PUBLIC cxx_std_20)
target_link_libraries(tt_calibration PUBLIC tt::dynamics Eigen3::Eigen)
tt_warnings(tt_calibration)
