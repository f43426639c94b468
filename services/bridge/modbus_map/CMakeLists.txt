# tt::modbus_map: the bridge <-> servo controller register map (services/bridge/REGISTER_MAP.md). Pure
# translation, no libmodbus, so the bridge, the emulator and the tests share one definition.
add_library(tt_modbus_map src/register_map.cpp)
add_library(tt::modbus_map ALIAS tt_modbus_map)
target_include_directories(tt_modbus_map PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tt_modbus_map PRIVATE spdlog::spdlog)
target_compile_features(tt_modbus_map PUBLIC cxx_std_20)
tt_warnings(tt_modbus_map)
