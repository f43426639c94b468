# tt_core: the mechanism and actuator models, closed-form kinematics, loaded statics, the limit checks and the
# workspace check.
# Eigen only in its interface; nlohmann_json is a private detail of the mechanism-file loader.
add_library(tt_core
  src/actuator.cpp
  src/mechanism.cpp
  src/mechanism_file.cpp
  src/kinematics.cpp
  src/statics.cpp
  src/limits.cpp
  src/workspace.cpp
  src/trajectory.cpp
  src/rest.cpp)
add_library(tt::core ALIAS tt_core)
target_include_directories(tt_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(tt_core PUBLIC cxx_std_20)
target_link_libraries(tt_core
  PUBLIC Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(tt_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
tt_warnings(tt_core)
