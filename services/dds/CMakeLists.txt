# tt::dds: the DDS plumbing every service and client shares (participant from an XML profile, typed writers
# and readers, wait loop, signal handling, logging, process skeleton).
add_library(tt_dds
  src/clock.cpp
  src/endpoint.cpp
  src/logging.cpp
  src/node.cpp
  src/options.cpp
  src/participant.cpp
  src/shutdown.cpp
  src/wait_loop.cpp)
add_library(tt::dds ALIAS tt_dds)
target_sources(tt_dds PRIVATE
  include/tt/dds/clock.hpp
  include/tt/dds/endpoint.hpp
  include/tt/dds/error.hpp
  include/tt/dds/logging.hpp
  include/tt/dds/node.hpp
  include/tt/dds/options.hpp
  include/tt/dds/participant.hpp
  include/tt/dds/shutdown.hpp
  include/tt/dds/wait_loop.hpp)
target_include_directories(tt_dds PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(tt_dds PUBLIC tt::msgs fastrtps spdlog::spdlog)
target_compile_features(tt_dds PUBLIC cxx_std_20)
# The `local` profile of this checkout: what a process uses when nothing else is configured (DESIGN.md §5).
set(TT_DEFAULT_PROFILE_FILE "${PROJECT_SOURCE_DIR}/deploy/profiles/local.xml" CACHE FILEPATH
    "Fast DDS XML profile file used when none is given (--profile-file, TT_DDS_PROFILE_FILE, FASTRTPS_DEFAULT_PROFILES_FILE)")
target_compile_definitions(tt_dds PRIVATE "TT_DEFAULT_PROFILE_FILE=\"${TT_DEFAULT_PROFILE_FILE}\"")
tt_warnings(tt_dds)
