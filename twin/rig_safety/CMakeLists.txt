# The rig's lifecycle and safety rules, and how it follows the command stream, shared by every rig process
# (tt-twin, tt-bridge). No DDS, no physics.
add_library(tt_rig_safety src/rig_safety.cpp src/command_follower.cpp)
add_library(tt::rig_safety ALIAS tt_rig_safety)
target_include_directories(tt_rig_safety PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tt_rig_safety PUBLIC tt::core)
tt_warnings(tt_rig_safety)
