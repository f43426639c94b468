# tt-launch: no DDS of its own; it sets each child's profile, domain id and time base.
# The deployment-file parser is a library of its own so tests/launch can check it without starting processes.
add_library(tt_launch_deployment STATIC src/deployment.cpp)
add_library(tt::launch_deployment ALIAS tt_launch_deployment)
target_include_directories(tt_launch_deployment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tt_launch_deployment PRIVATE nlohmann_json::nlohmann_json)
tt_warnings(tt_launch_deployment)

add_executable(tt-launch src/main.cpp src/supervisor.cpp)
target_link_libraries(tt-launch PRIVATE tt::launch_deployment spdlog::spdlog)
tt_warnings(tt-launch)
