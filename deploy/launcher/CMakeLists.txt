# tt-launch: no DDS of its own; it sets each child's profile, domain id and time base, and for one host of an
# installation renders that host's profile (tinyxml2, the XML library Fast DDS itself uses).
# The file parsers and the renderer are a library of their own so tests/launch can check them without
# starting processes.
find_package(tinyxml2 REQUIRED)

add_library(tt_launch_deployment STATIC src/deployment.cpp src/installation.cpp)
add_library(tt::launch_deployment ALIAS tt_launch_deployment)
target_include_directories(tt_launch_deployment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tt_launch_deployment PRIVATE nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
tt_warnings(tt_launch_deployment)

add_executable(tt-launch src/main.cpp src/supervisor.cpp)
target_link_libraries(tt-launch PRIVATE tt::launch_deployment spdlog::spdlog)
tt_warnings(tt-launch)
