# Goal paths for the planner: pure functions of time, checked against the core's workspace. No DDS.
add_library(tt_planning
  src/path.cpp
  src/goal_paths.cpp
  src/path_check.cpp
  src/goal_runner.cpp)
add_library(tt::planning ALIAS tt_planning)
target_include_directories(tt_planning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tt_planning PUBLIC tt::core)
tt_warnings(tt_planning)
