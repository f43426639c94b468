# Modbus round trip, highest bridge cycle rate, cycle jitter at 500 Hz (against an in-process emulator on
# 127.0.0.1:15039); never run by ctest.
add_executable(bench_bridge bench_bridge.cpp)
target_link_libraries(bench_bridge PRIVATE tt::bridge_core tt::rig_emulator_core benchmark::benchmark)
tt_warnings(bench_bridge)
