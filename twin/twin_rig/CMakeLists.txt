# tt::twin_rig: the twin as a rig without transport (commands and lifecycle requests in; the sensors' report,
# the pose estimate and the plant's truth out). tt-twin (twin/app) is its DDS adapter.
add_library(tt_twin_rig src/twin_rig.cpp src/shadow_twin.cpp)
add_library(tt::twin_rig ALIAS tt_twin_rig)
target_sources(tt_twin_rig PRIVATE include/tt/twin_rig/twin_rig.hpp include/tt/twin_rig/shadow_twin.hpp)
target_include_directories(tt_twin_rig PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tt_twin_rig PUBLIC tt::dynamics tt::estimation tt::rig_safety)
target_compile_features(tt_twin_rig PUBLIC cxx_std_20)
tt_warnings(tt_twin_rig)
