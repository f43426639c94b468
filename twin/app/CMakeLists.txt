# tt-twin: main() dispatches between the offline mode (offline_run.cpp, no DDS) and, when built with DDS,
# the twin process (twin_node.cpp, added beside it with TT_TWIN_HAS_DDS_NODE defined).
add_executable(tt-twin main.cpp offline_run.cpp)
target_link_libraries(tt-twin PRIVATE tt::scenario tt::dynamics spdlog::spdlog)
tt_warnings(tt-twin)
