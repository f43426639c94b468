# tt_generate_idl(<target>
#                 IDL_FILES <file.idl>...        IDL sources (absolute or relative to the current source dir)
#                 OUTPUT_SUBDIR <dir>            where, under ${CMAKE_CURRENT_BINARY_DIR}/generated, the code goes
#                 [INCLUDE_DIRS <dir>...])       extra -I paths for #include between IDL files
#
# Runs fastddsgen at build time, into the build tree only (generated code is never committed), and adds the
# generated sources to <target>, which must already exist. Fast DDS ships no CMake helper for this.
#
# One fastddsgen invocation handles every file: the JVM start-up is most of its cost. -typeobject is left
# out on purpose: type objects are a Fast DDS extension that breaks interoperability with Cyclone DDS, and
# our types are plain. The generated headers are included as <OUTPUT_SUBDIR/Name.h>, Name.h for the type and
# NamePubSubTypes.h for its TopicDataType.
find_program(TT_FASTDDSGEN fastddsgen REQUIRED DOC "eProsima Fast DDS-Gen (IDL to C++ generator)")

function(tt_generate_idl target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "OUTPUT_SUBDIR" "IDL_FILES;INCLUDE_DIRS")
  if(NOT TARGET ${target})
    message(FATAL_ERROR "tt_generate_idl: target '${target}' does not exist")
  endif()
  if(NOT arg_IDL_FILES)
    message(FATAL_ERROR "tt_generate_idl: no IDL_FILES given")
  endif()
  if(NOT arg_OUTPUT_SUBDIR)
    message(FATAL_ERROR "tt_generate_idl: OUTPUT_SUBDIR is required")
  endif()

  set(root "${CMAKE_CURRENT_BINARY_DIR}/generated")
  set(out "${root}/${arg_OUTPUT_SUBDIR}")
  set(idl_abs "")
  set(outputs "")
  set(include_flags "")
  foreach(dir IN LISTS arg_INCLUDE_DIRS)
    list(APPEND include_flags -I "${dir}")
  endforeach()
  foreach(idl IN LISTS arg_IDL_FILES)
    cmake_path(ABSOLUTE_PATH idl BASE_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" NORMALIZE OUTPUT_VARIABLE abs)
    cmake_path(GET abs STEM stem)
    list(APPEND idl_abs "${abs}")
    list(APPEND outputs "${out}/${stem}.h" "${out}/${stem}.cxx"
                        "${out}/${stem}PubSubTypes.h" "${out}/${stem}PubSubTypes.cxx")
  endforeach()

  add_custom_command(
    OUTPUT ${outputs}
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${out}"
    COMMAND "${TT_FASTDDSGEN}" -replace -d "${out}" ${include_flags} ${idl_abs}
    DEPENDS ${idl_abs}
    COMMENT "fastddsgen: generating C++ for ${target} (${arg_OUTPUT_SUBDIR})"
    VERBATIM)

  target_sources(${target} PRIVATE ${outputs})
  # SYSTEM: the generated code is not ours to keep warning-clean; our own code including it stays strict.
  target_include_directories(${target} SYSTEM PUBLIC "$<BUILD_INTERFACE:${root}>")
endfunction()
