# tt-planner: a thin adapter over tt::planning.
add_executable(tt-planner src/main.cpp src/planner_node.cpp)
target_link_libraries(tt-planner PRIVATE tt::dds tt::convert_planning tt::planning tt::cli)
tt_warnings(tt-planner)
