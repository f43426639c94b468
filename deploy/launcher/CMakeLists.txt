# tt-launch: no DDS of its own; it sets each child's profile, domain id and time base.
add_executable(tt-launch src/main.cpp src/deployment.cpp src/supervisor.cpp)
target_link_libraries(tt-launch PRIVATE nlohmann_json::nlohmann_json spdlog::spdlog)
tt_warnings(tt-launch)
