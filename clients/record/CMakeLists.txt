# tt-record, and tt::recording: what tt-record and tt-replay share (topic table, raw CDR endpoints, the
# self-contained IDL schemas, QoS as channel metadata).

# The IDL files, embedded verbatim at build time (the schema of a recording must be the IDL of its build).
set(tt_idl_inputs "")
foreach(idl IN ITEMS MessageHeader RigDescription Goal GoalStatus Setpoint ActuatorCommand IkStatus RigState
                     RigControl TwinTruth Health Alarm)
  list(APPEND tt_idl_inputs "${TT_IDL_DIR}/${idl}.idl")
endforeach()
set(tt_idl_embedded "${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_idl.cpp")
add_custom_command(
  OUTPUT "${tt_idl_embedded}"
  COMMAND "${CMAKE_COMMAND}" "-DOUTPUT=${tt_idl_embedded}" "-DIDL_FILES=${tt_idl_inputs}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedIdl.cmake"
  DEPENDS ${tt_idl_inputs} "${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedIdl.cmake"
  COMMENT "Embedding idl/*.idl for the MCAP schemas"
  VERBATIM)

add_library(tt_recording
  src/raw.cpp
  src/schemas.cpp
  src/sequence_gaps.cpp
  src/topics.cpp
  "${tt_idl_embedded}")
add_library(tt::recording ALIAS tt_recording)
target_sources(tt_recording PRIVATE
  include/tt/record/raw.hpp
  include/tt/record/schemas.hpp
  include/tt/record/sequence_gaps.hpp
  include/tt/record/topics.hpp)
target_include_directories(tt_recording PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(tt_recording PUBLIC tt::mcap tt::dds tt::msgs)
target_compile_features(tt_recording PUBLIC cxx_std_20)
tt_warnings(tt_recording)

add_executable(tt-record src/recorder.cpp src/record_main.cpp)
target_sources(tt-record PRIVATE src/recorder.hpp)
target_link_libraries(tt-record PRIVATE tt::recording tt::cli)
tt_warnings(tt-record)
