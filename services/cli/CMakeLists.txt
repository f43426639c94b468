# Command-line options of the services, after tt::dds has taken the DDS ones.
add_library(tt_cli INTERFACE)
add_library(tt::cli ALIAS tt_cli)
target_include_directories(tt_cli INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(tt_cli INTERFACE cxx_std_20)
# realtime.hpp logs through the process's spdlog logger.
target_link_libraries(tt_cli INTERFACE spdlog::spdlog)
