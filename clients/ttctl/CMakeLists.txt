# ttctl: the command-line client. The offline subcommands (kinematics) need no DDS, so the target builds with
# TT_WITH_DDS=OFF; DDS subcommands add their sources below under if(TT_WITH_DDS).
add_executable(ttctl
  main.cpp
  kinematics.cpp)
target_link_libraries(ttctl PRIVATE tt::core nlohmann_json::nlohmann_json spdlog::spdlog)
tt_warnings(ttctl)
