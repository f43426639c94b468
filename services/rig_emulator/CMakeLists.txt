# tt-rig-emulator: the servo controller's stand-in (Modbus/TCP server over the hydraulic twin model).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBMODBUS REQUIRED IMPORTED_TARGET libmodbus)

# The controller and the server as a library, so the tests drive them without a process.
add_library(tt_rig_emulator_core src/controller.cpp src/faults.cpp src/server.cpp)
add_library(tt::rig_emulator_core ALIAS tt_rig_emulator_core)
target_include_directories(tt_rig_emulator_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tt_rig_emulator_core PUBLIC tt::dynamics tt::modbus_map PRIVATE PkgConfig::LIBMODBUS spdlog::spdlog)
tt_warnings(tt_rig_emulator_core)

add_executable(tt-rig-emulator src/main.cpp src/truth_publisher.cpp)
target_link_libraries(tt-rig-emulator PRIVATE tt::rig_emulator_core tt::dds tt::msgs tt::convert_dynamics tt::cli)
tt_warnings(tt-rig-emulator)
