# Messages <-> core types. No transport: the services call these between their readers and the core.
add_library(tt_convert src/rig_description.cpp src/goal.cpp src/pose_estimate.cpp src/fault_bits.cpp)
add_library(tt::convert ALIAS tt_convert)
target_include_directories(tt_convert PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tt_convert PUBLIC tt::msgs tt::dynamics tt::feedforward tt::planning tt::estimation
                                 PRIVATE tt::rig_safety)
tt_warnings(tt_convert)
