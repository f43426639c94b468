# tt-mission: runs goals on a live rig and scores them (the main job's client).
add_executable(tt-mission src/main.cpp src/scorecard.cpp)
target_link_libraries(tt-mission PRIVATE tt::dds tt::cli nlohmann_json::nlohmann_json)
tt_warnings(tt-mission)
