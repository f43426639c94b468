# ttctl: the command-line client. The offline subcommands (kinematics) need no DDS, so the target builds with
# TT_WITH_DDS=OFF; the DDS subcommands (goal, cancel, status, echo, rig) are added under if(TT_WITH_DDS).
add_executable(ttctl
  main.cpp
  kinematics.cpp)
target_link_libraries(ttctl PRIVATE tt::core nlohmann_json::nlohmann_json spdlog::spdlog)
if(TT_WITH_DDS)
  target_sources(ttctl PRIVATE
    dds_cli.cpp
    echo.cpp
    goal.cpp
    rig.cpp)
  target_link_libraries(ttctl PRIVATE tt::msgjson tt::dds)
  target_compile_definitions(ttctl PRIVATE TT_WITH_DDS=1)
else()
  target_compile_definitions(ttctl PRIVATE TT_WITH_DDS=0)
endif()
tt_warnings(ttctl)
