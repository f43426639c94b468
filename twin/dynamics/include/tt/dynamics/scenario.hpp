#pragma once
// The offline scenario file of `tt-twin --offline` (format: twin/dynamics/README.md) and the JSON line the
// twin writes per output sample. Target tt::scenario (JSON is a private dependency).

#include <filesystem>
#include <string>
#include <string_view>
#include "tt/dynamics/simulator.hpp"

namespace tt::dynamics {

/// Everything one offline run needs.
struct Scenario {
  Model model{};
  State initial{};
  CommandSchedule commands{};
  double duration{1.0};      ///< simulated time [s]
  double output_every{0.01}; ///< output interval [s]; a sample is also written at t = 0 and at the end
};

/// Parses the text of a scenario. Throws std::invalid_argument whose message names the offending member by
/// its path (e.g. "scenario.actuator.k_a: must be a number"), also for unknown members (most likely misspelt).
[[nodiscard]] Scenario parse_scenario(std::string_view json_text);

/// Reads and parses a scenario file; the message also names the file.
[[nodiscard]] Scenario load_scenario(const std::filesystem::path& path);

/// One output line (no trailing newline): {"t","r","quat_wxyz","euler_zyx","v","omega_body","l","f",
/// "tension","energy","l_cmd","slack"} and, for the hydraulic model, "p_a","p_b".
[[nodiscard]] std::string sample_to_json_line(const Model& model, const Sample& sample);

}  // namespace tt::dynamics
