# tt-ik: a thin adapter between the DDS topics and tt::ik::SetpointIk (twin/ik, the per-setpoint logic).
add_executable(tt-ik src/main.cpp src/ik_node.cpp)
target_link_libraries(tt-ik PRIVATE tt::dds tt::convert_feedforward tt::convert_planning tt::ik tt::cli)
tt_warnings(tt-ik)
