#pragma once
// The mechanism file (deploy/mechanism/*.json): a JSON object whose "mechanism" member holds exactly the
// fields of tt::Mechanism under their C++ names, SI units:
//   { "mechanism": { "d": .., "D": .., "k": .., "spring_damping": .., "cable_tension_min": ..,
//                    "condition_number_max": ..,
//                    "actuator": { "length_min": .., "length_max": .., "force_min": .., "force_max": ..,
//                                  "speed_max": .., "acceleration_max": .. },
//                    "platform": { "mass": .., "inertia_body": [[..],[..],[..]] } } }
// Other top-level members (e.g. "description", "fields") are documentation and ignored. Every field of
// "mechanism" is required; an unknown field is an error (it is most likely a misspelt one).
//
// A rig file may also carry an optional top-level "model": what a fitted rig (tt-calibrate) knows beyond the
// mechanism, read by tt-twin and tt-rig-emulator (a file without it means the nominal values):
//   "model": { "spring_stiffness_scale": [s0, s1, s2],  // spring i's stiffness is k s_i [-]
//              "payload_mass": ..,                       // point mass at the centroid [kg]
//              "actuator": { "kind": "rigid"|"servo"|"hydraulic",
//                            "rigid": { "baumgarte_beta": .. },
//                            "servo": { "k_a": .., "c_a": .. },
//                            "hydraulic": { <the fields of tt::HydraulicParams under their C++ names> } } }
// Every member of "model" is optional, and so is every field inside "rigid", "servo" and "hydraulic" (an
// absent one keeps tt::ActuatorParams' default); unknown fields are errors as in "mechanism". A process's
// command-line options still override what the file says.

#include <filesystem>
#include <string>
#include <string_view>

#include <optional>

#include "tt/core/actuator.hpp"
#include "tt/core/mechanism.hpp"

namespace tt {

/// Reads and validates a mechanism file. Throws std::invalid_argument naming the file and, for a bad field,
/// its path, e.g. "mechanism.actuator.length_min: must be < length_max".
[[nodiscard]] Mechanism load_mechanism(const std::filesystem::path& path);

/// The same from the text of such a file.
[[nodiscard]] Mechanism mechanism_from_json(std::string_view json_text);

/// The text of a mechanism file describing `mechanism` (round-trips through mechanism_from_json exactly).
[[nodiscard]] std::string mechanism_to_json(const Mechanism& mechanism);

/// The optional "model" section of a rig file.
struct RigModel {
  Vec3 spring_stiffness_scale{Vec3::Ones()};  ///< spring i's stiffness is mechanism.k * this[i] [-]
  double payload_mass{0.0};                   ///< point mass fixed at the centroid [kg]
  std::optional<ActuatorParams> actuator{};   ///< absent: the process's own default and options
};

/// A whole rig file: the mechanism and the optional model section.
struct RigFile {
  Mechanism mechanism{};
  RigModel model{};
};

/// Reads and validates a rig file (the mechanism and its optional "model"); errors as load_mechanism's.
/// load_mechanism(path) is load_rig_file(path).mechanism: one parser for both.
[[nodiscard]] RigFile load_rig_file(const std::filesystem::path& path);
[[nodiscard]] RigFile rig_file_from_json(std::string_view json_text);
/// The text of a rig file with its "model" section (round-trips through rig_file_from_json exactly).
/// `description` goes into the file's "description" member when not empty.
[[nodiscard]] std::string rig_file_to_json(const RigFile& rig, const std::string& description = "");

}  // namespace tt
