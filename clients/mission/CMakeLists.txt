# tt-mission: runs goals on a live rig and scores them (the main job's client).
add_library(tt_mission_scorecard src/scorecard.cpp)
add_library(tt::mission_scorecard ALIAS tt_mission_scorecard)
target_include_directories(tt_mission_scorecard PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tt_mission_scorecard PUBLIC nlohmann_json::nlohmann_json)
tt_warnings(tt_mission_scorecard)

add_executable(tt-mission src/main.cpp)
target_link_libraries(tt-mission PRIVATE tt::dds tt::cli tt::mission_scorecard)
tt_warnings(tt-mission)
