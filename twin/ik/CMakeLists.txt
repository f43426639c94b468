# tt::ik: what tt-ik does with each setpoint (the state along a goal, the restart decision, the quasi-static and
# dynamic modes, the limit checks, which verdicts to report), on top of the feed-forward. No DDS: services/ik is
# its adapter.
add_library(tt_ik src/setpoint_ik.cpp)
add_library(tt::ik ALIAS tt_ik)
target_sources(tt_ik PRIVATE include/tt/ik/setpoint_ik.hpp)
target_include_directories(tt_ik PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tt_ik PUBLIC tt::feedforward tt::core)
target_compile_features(tt_ik PUBLIC cxx_std_20)
tt_warnings(tt_ik)
