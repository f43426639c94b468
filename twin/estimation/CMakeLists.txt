# tt_estimation: the model-based pose and velocity estimate from the measured actuator lengths, rates and
# forces (README.md). Eigen and tt::core only: tt-bridge and tt-twin link it, and it must not bring SUNDIALS.
add_library(tt_estimation
  src/model.cpp
  src/platform_dynamics.cpp
  src/pose_estimator.cpp
  src/quasi_static.cpp)
add_library(tt::estimation ALIAS tt_estimation)
target_include_directories(tt_estimation
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(tt_estimation PUBLIC cxx_std_20)
target_link_libraries(tt_estimation PUBLIC tt::core Eigen3::Eigen)
set_target_properties(tt_estimation PROPERTIES POSITION_INDEPENDENT_CODE ON)
tt_warnings(tt_estimation)
