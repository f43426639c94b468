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

#include <filesystem>
#include <string>
#include <string_view>

#include "tt/core/mechanism.hpp"

namespace tt {

/// Reads and validates a mechanism file. Throws std::invalid_argument naming the file and, for a bad field,
/// its path, e.g. "mechanism.actuator.length_min: must be < length_max".
[[nodiscard]] Mechanism load_mechanism(const std::filesystem::path& path);

/// The same from the text of such a file.
[[nodiscard]] Mechanism mechanism_from_json(std::string_view json_text);

/// The text of a mechanism file describing `mechanism` (round-trips through mechanism_from_json exactly).
[[nodiscard]] std::string mechanism_to_json(const Mechanism& mechanism);

}  // namespace tt
