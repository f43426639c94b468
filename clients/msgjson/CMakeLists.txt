# tt::msgjson: JSON for every message type of idl/ (both directions), and the echo registry that subscribes to
# any tt/ topic by name and prints its samples as JSON lines (ttctl echo, ttctl status).
add_library(tt_msgjson
  src/msgjson.cpp
  src/echo.cpp)
add_library(tt::msgjson ALIAS tt_msgjson)
target_sources(tt_msgjson PRIVATE
  include/tt/msgjson/msgjson.hpp
  include/tt/msgjson/echo.hpp)
target_include_directories(tt_msgjson PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(tt_msgjson PUBLIC tt::msgs tt::dds nlohmann_json::nlohmann_json)
target_compile_features(tt_msgjson PUBLIC cxx_std_20)
tt_warnings(tt_msgjson)
