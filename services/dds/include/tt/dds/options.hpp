#pragma once
// How a process finds its DDS configuration: which XML profile file, which participant profile, which domain.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace tt::dds {

struct DdsOptions {
  /// XML profile file to load. Empty: only what Fast DDS loads by itself (FASTRTPS_DEFAULT_PROFILES_FILE,
  /// ./DEFAULT_FASTRTPS_PROFILES.xml), and, when neither of those exists, the `local` profile of this
  /// checkout (default_profile_file()).
  std::filesystem::path profile_file{};
  /// Participant profile in that file.
  std::string profile{"tt_local"};
  /// DDS domain id, 0..232 (the RTPS port mapping allows no more).
  int domain_id{0};
};

/// Options from the environment: TT_DDS_PROFILE_FILE, TT_DDS_PROFILE, TT_DOMAIN_ID; defaults for the rest.
/// Throws std::invalid_argument for a malformed TT_DOMAIN_ID.
[[nodiscard]] DdsOptions dds_options_from_env();

/// The environment's options (as above), overridden by command-line options, which are removed from `args`
/// so that the caller parses only its own: `--profile-file FILE`, `--profile NAME`, `--domain ID` (also as
/// `--opt=value`). Throws std::invalid_argument for a missing or malformed value.
[[nodiscard]] DdsOptions parse_dds_options(std::vector<std::string>& args);

/// Help text of the options above, for a service's --help.
[[nodiscard]] std::string_view dds_options_help();

/// deploy/profiles/local.xml of the source tree this was built from.
[[nodiscard]] std::filesystem::path default_profile_file();

/// Parses a domain id, throwing std::invalid_argument naming `what` if it is not an integer in 0..232.
[[nodiscard]] int parse_domain_id(std::string_view text, std::string_view what);

}  // namespace tt::dds
