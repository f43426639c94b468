# tt::monitor: residuals, learned thresholds and the alarm detector (no DDS); tt-monitor: its DDS adapter.
add_library(tt_monitor src/thresholds.cpp src/detector.cpp)
add_library(tt::monitor ALIAS tt_monitor)
target_sources(tt_monitor PRIVATE include/tt/monitor/residual.hpp include/tt/monitor/thresholds.hpp
                                  include/tt/monitor/detector.hpp)
target_include_directories(tt_monitor PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tt_monitor PUBLIC tt::core PRIVATE nlohmann_json::nlohmann_json)
target_compile_features(tt_monitor PUBLIC cxx_std_20)
tt_warnings(tt_monitor)

add_executable(tt-monitor src/main.cpp)
target_link_libraries(tt-monitor PRIVATE tt::monitor tt::dds tt::convert tt::cli)
tt_warnings(tt-monitor)
