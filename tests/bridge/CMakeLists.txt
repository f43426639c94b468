# tt-bridge and tt-rig-emulator. Unit (no network, no DDS): the register map, the bridge's cycle logic, the
# emulated controller. DDS (label dds, domains 100..109, Modbus ports 15030..15039 on 127.0.0.1): the
# processes with fault injection.
add_executable(tt_bridge_unit_test register_map_test.cpp bridge_core_test.cpp emulator_test.cpp)
target_link_libraries(tt_bridge_unit_test PRIVATE tt::bridge_core tt::rig_emulator_core GTest::gtest_main)
tt_warnings(tt_bridge_unit_test)
gtest_discover_tests(tt_bridge_unit_test PROPERTIES LABELS unit)
