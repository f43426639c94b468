add_subdirectory(cli)
add_subdirectory(dds)
add_subdirectory(convert)
add_subdirectory(planner)
