# tt-replay: publishes an MCAP recording of tt/ topics (DESIGN.md §6).
add_library(tt_replay_plan src/plan.cpp)
add_library(tt::replay_plan ALIAS tt_replay_plan)
target_sources(tt_replay_plan PRIVATE include/tt/replay/plan.hpp)
target_include_directories(tt_replay_plan PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(tt_replay_plan PUBLIC tt::mcap)
tt_warnings(tt_replay_plan)

add_executable(tt-replay src/replay_main.cpp)
target_link_libraries(tt-replay PRIVATE tt::replay_plan tt::recording tt::cli)
tt_warnings(tt-replay)
