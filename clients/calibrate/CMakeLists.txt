# tt-calibrate: identifies the rig from an MCAP recording (README.md is the contract). The identification
# itself is tt::calibration (twin/calibration, no DDS, no MCAP); this folder reads recordings and writes files.
add_library(tt_calibrate_reader src/recording_reader.cpp)
add_library(tt::calibrate_reader ALIAS tt_calibrate_reader)
target_sources(tt_calibrate_reader PRIVATE include/tt/calibrate/recording_reader.hpp)
target_include_directories(tt_calibrate_reader PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(tt_calibrate_reader PUBLIC tt::calibration tt::mcap tt::msgs)
target_compile_features(tt_calibrate_reader PUBLIC cxx_std_20)
tt_warnings(tt_calibrate_reader)

add_executable(tt-calibrate src/calibrate_main.cpp)
target_link_libraries(tt-calibrate PRIVATE tt::calibrate_reader tt::calibration tt::cli nlohmann_json::nlohmann_json
                      spdlog::spdlog)
tt_warnings(tt-calibrate)
