# tt-twin: main() dispatches between the offline mode (offline_run.cpp, no DDS) and, when built with DDS,
# the twin process (twin_node.cpp, with TT_TWIN_HAS_DDS_NODE defined).
add_executable(tt-twin main.cpp offline_run.cpp)
target_link_libraries(tt-twin PRIVATE tt::scenario tt::dynamics spdlog::spdlog)
if(TT_WITH_DDS)
  target_sources(tt-twin PRIVATE twin_node.cpp shadow_node.cpp)
  target_compile_definitions(tt-twin PRIVATE TT_TWIN_HAS_DDS_NODE "TT_VERSION=\"${PROJECT_VERSION}\"")
  target_link_libraries(tt-twin PRIVATE tt::dds tt::convert_dynamics tt::cli tt::twin_rig)
endif()
tt_warnings(tt-twin)
