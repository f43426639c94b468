# tt-view: the rig live in a browser and in Foxglove (Foxglove WebSocket protocol, cdr + json channels) and a
# page of its own. tt::view is the protocol core (no sockets, no DDS: unit-tested); tt_view_socket is the
# websocketpp layer; tt-view glues them to DDS.
find_package(websocketpp REQUIRED)
find_package(Threads REQUIRED)

add_library(tt_view
  src/options.cpp
  src/protocol.cpp
  src/send_queue.cpp)
add_library(tt::view ALIAS tt_view)
target_sources(tt_view PRIVATE
  include/tt/view/options.hpp
  include/tt/view/protocol.hpp
  include/tt/view/send_queue.hpp)
target_include_directories(tt_view PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
target_link_libraries(tt_view PUBLIC nlohmann_json::nlohmann_json PRIVATE tt::cli)
target_compile_features(tt_view PUBLIC cxx_std_20)
tt_warnings(tt_view)

# Debian 12's websocketpp 0.8.2 does not compile as C++20 (template-id constructors, CWG 2237): the socket
# layer is C++17, and its header (src/socket_server.hpp) uses nothing of ours.
add_library(tt_view_socket STATIC src/socket_server.cpp)
target_sources(tt_view_socket PRIVATE src/socket_server.hpp)
set_target_properties(tt_view_socket PROPERTIES CXX_STANDARD 17)
target_compile_definitions(tt_view_socket PRIVATE ASIO_STANDALONE _WEBSOCKETPP_CPP11_STL_)
target_link_libraries(tt_view_socket PRIVATE websocketpp::websocketpp spdlog::spdlog Threads::Threads)
tt_warnings(tt_view_socket)

# The page, copied into the build tree, from where tt-view serves it (--web-dir overrides).
set(tt_view_web_files index.html view.js view.css)
set(tt_view_web_dir "${CMAKE_CURRENT_BINARY_DIR}/web")
set(tt_view_web_outputs "")
foreach(file IN LISTS tt_view_web_files)
  add_custom_command(OUTPUT "${tt_view_web_dir}/${file}"
                     COMMAND "${CMAKE_COMMAND}" -E copy "${CMAKE_CURRENT_SOURCE_DIR}/web/${file}" "${tt_view_web_dir}/${file}"
                     DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/web/${file}"
                     COMMENT "tt-view page: ${file}"
                     VERBATIM)
  list(APPEND tt_view_web_outputs "${tt_view_web_dir}/${file}")
endforeach()
add_custom_target(tt_view_web DEPENDS ${tt_view_web_outputs})

add_executable(tt-view
  src/control_writers.cpp
  src/gateway.cpp
  src/topic_taps.cpp
  src/view_main.cpp
  src/web_files.cpp)
target_sources(tt-view PRIVATE src/control_writers.hpp src/gateway.hpp src/topic_taps.hpp src/web_files.hpp)
target_link_libraries(tt-view PRIVATE tt::view tt_view_socket tt::recording tt::msgjson tt::dds spdlog::spdlog)
target_compile_definitions(tt-view PRIVATE "TT_VIEW_WEB_DIR=\"${tt_view_web_dir}\"")
add_dependencies(tt-view tt_view_web)
tt_warnings(tt-view)
