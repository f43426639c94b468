#pragma once
// What deployment files and installation files share: the process entry and the refusal format
// ("FILE: field: what", thrown as std::invalid_argument; tt-launch reports it and exits 2).

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "tt/launch/deployment.hpp"

namespace tt::launch::detail {

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& field, const std::string& what);

/// The whole file as JSON; refuses an unreadable file, invalid JSON and a top level that is not an object.
nlohmann::json read_json_object(const std::filesystem::path& file);

std::string required_string(const std::filesystem::path& file, const nlohmann::json& object, const std::string& key,
                            const std::string& where);

/// A process entry (name, executable, args, env, task, start_delay_s); WHERE is its field path, e.g.
/// "processes[2]". Unknown keys are left to the caller (an installation's process also has rig and profile).
ProcessSpec parse_process(const std::filesystem::path& file, const nlohmann::json& j, const std::string& where);

/// PATH as written in FILE: absolute, or relative to FILE's folder.
std::filesystem::path relative_to(const std::filesystem::path& file, const std::string& path);

}  // namespace tt::launch::detail
