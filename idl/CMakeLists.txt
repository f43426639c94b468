# The message types of every tt/ topic (DESIGN.md §2), generated at build time into one library, tt::msgs.
include("${CMAKE_CURRENT_SOURCE_DIR}/FastDdsGen.cmake")

# MessageHeader.idl first: every other type includes it.
set(TT_IDL_FILES
  MessageHeader.idl
  RigDescription.idl
  Goal.idl
  GoalStatus.idl
  Setpoint.idl
  ActuatorCommand.idl
  IkStatus.idl
  RigState.idl
  RigControl.idl
  TwinTruth.idl
  Health.idl
  Alarm.idl)
# The IDL text is also what tt-record stores as the MCAP schema (DESIGN.md §6).
set(TT_IDL_DIR "${CMAKE_CURRENT_SOURCE_DIR}" CACHE INTERNAL "Folder of the tt IDL files")

add_library(tt_msgs)
add_library(tt::msgs ALIAS tt_msgs)
tt_generate_idl(tt_msgs IDL_FILES ${TT_IDL_FILES} OUTPUT_SUBDIR tt/msgs INCLUDE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}")
target_sources(tt_msgs PRIVATE include/tt/msgs/topics.hpp include/tt/msgs/goal_refusal.hpp)
target_include_directories(tt_msgs PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(tt_msgs PUBLIC fastcdr fastrtps)
target_compile_features(tt_msgs PUBLIC cxx_std_20)
set_target_properties(tt_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
# fastddsgen 2.3's output compiles clean under our warning set; consumers see its headers as SYSTEM headers.
tt_warnings(tt_msgs)
