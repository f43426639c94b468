# Messages <-> core types. No transport: the services call these between their readers and the core.
# One target per core library converted to, so that a process links only what it uses: tt::convert (the
# mechanism, actuators and load of a RigDescription; the pose estimate in RigState; the rig mode and fault bits;
# array helpers)
# needs the core and tt::estimation alone, and only the processes that integrate a plant link
# tt::convert_dynamics and, through it, SUNDIALS.
add_library(tt_convert src/rig_description.cpp src/pose_estimate.cpp src/rig_mode.cpp)
add_library(tt::convert ALIAS tt_convert)
target_include_directories(tt_convert PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tt_convert PUBLIC tt::msgs tt::core tt::estimation tt::rig_safety)
tt_warnings(tt_convert)

# RigDescription <-> tt::dynamics::Model, and a plant's TwinTruth (tt-twin, tt-rig-emulator).
add_library(tt_convert_dynamics src/dynamics_model.cpp)
add_library(tt::convert_dynamics ALIAS tt_convert_dynamics)
target_link_libraries(tt_convert_dynamics PUBLIC tt::convert tt::dynamics)
tt_warnings(tt_convert_dynamics)

# RigDescription -> tt::feedforward::FeedForwardModel (tt-ik).
add_library(tt_convert_feedforward src/feedforward_model.cpp)
add_library(tt::convert_feedforward ALIAS tt_convert_feedforward)
target_link_libraries(tt_convert_feedforward PUBLIC tt::convert tt::feedforward)
tt_warnings(tt_convert_feedforward)

# Goal / GoalStatus / Setpoint <-> the planning core (tt-planner).
add_library(tt_convert_planning src/goal.cpp)
add_library(tt::convert_planning ALIAS tt_convert_planning)
target_link_libraries(tt_convert_planning PUBLIC tt::convert tt::planning)
tt_warnings(tt_convert_planning)
