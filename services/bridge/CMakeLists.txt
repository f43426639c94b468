# The hardware bridge: the register map library (shared with tt-rig-emulator) and tt-bridge.
add_subdirectory(modbus_map)

find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBMODBUS REQUIRED IMPORTED_TARGET libmodbus)

# The cycle logic and the Modbus client as a library, so the tests and the benchmark use them directly.
add_library(tt_bridge_core src/bridge_core.cpp src/watches.cpp src/modbus_client.cpp)
add_library(tt::bridge_core ALIAS tt_bridge_core)
target_include_directories(tt_bridge_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tt_bridge_core PUBLIC tt::modbus_map tt::rig_safety tt::core tt::msgs tt::estimation
                      PRIVATE tt::convert PkgConfig::LIBMODBUS spdlog::spdlog)
tt_warnings(tt_bridge_core)

add_executable(tt-bridge src/main.cpp src/bridge_node.cpp)
target_link_libraries(tt-bridge PRIVATE tt::bridge_core tt::dds tt::convert tt::cli)
tt_warnings(tt-bridge)
