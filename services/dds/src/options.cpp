#include "tt/dds/options.hpp"

#include <charconv>
#include <cstdlib>
#include <stdexcept>
#include <string>

#ifndef TT_DEFAULT_PROFILE_FILE
#error "TT_DEFAULT_PROFILE_FILE must be defined by the build (deploy/profiles/local.xml)"
#endif

namespace tt::dds {
namespace {

const char* env(const char* name) {
  const char* value = std::getenv(name);
  return (value != nullptr && *value != '\0') ? value : nullptr;
}

}  // namespace

int parse_domain_id(std::string_view text, std::string_view what) {
  int value = -1;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc{} || ptr != end || value < 0 || value > 232) {
    throw std::invalid_argument(std::string{what} + ": '" + std::string{text} +
                                "' is not a DDS domain id (an integer in 0..232)");
  }
  return value;
}

DdsOptions dds_options_from_env() {
  DdsOptions options;
  if (const char* file = env("TT_DDS_PROFILE_FILE")) options.profile_file = file;
  if (const char* profile = env("TT_DDS_PROFILE")) options.profile = profile;
  if (const char* domain = env("TT_DOMAIN_ID")) options.domain_id = parse_domain_id(domain, "TT_DOMAIN_ID");
  return options;
}

DdsOptions parse_dds_options(std::vector<std::string>& args) {
  DdsOptions options = dds_options_from_env();
  std::vector<std::string> rest;
  rest.reserve(args.size());
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    std::string key = arg;
    std::string value;
    bool has_value = false;
    if (const auto eq = arg.find('='); arg.starts_with("--") && eq != std::string::npos) {
      key = arg.substr(0, eq);
      value = arg.substr(eq + 1);
      has_value = true;
    }
    if (key != "--profile-file" && key != "--profile" && key != "--domain") {
      rest.push_back(arg);
      continue;
    }
    if (!has_value) {
      if (i + 1 >= args.size()) throw std::invalid_argument(key + ": missing value");
      value = args[++i];
    }
    if (value.empty()) throw std::invalid_argument(key + ": empty value");
    if (key == "--profile-file") {
      options.profile_file = value;
    } else if (key == "--profile") {
      options.profile = value;
    } else {
      options.domain_id = parse_domain_id(value, "--domain");
    }
  }
  args = std::move(rest);
  return options;
}

std::string_view dds_options_help() {
  return "DDS options:\n"
         "  --profile-file FILE  Fast DDS XML profile file (env TT_DDS_PROFILE_FILE; default: Fast DDS's\n"
         "                       FASTRTPS_DEFAULT_PROFILES_FILE, else the `local` profile)\n"
         "  --profile NAME       participant profile in that file (env TT_DDS_PROFILE; default tt_local)\n"
         "  --domain ID          DDS domain id, 0..232 (env TT_DOMAIN_ID; default 0)\n"
         "  env TT_LOG_LEVEL     trace, debug, info, warn, error, critical, off (default info)\n";
}

std::filesystem::path default_profile_file() { return std::filesystem::path{TT_DEFAULT_PROFILE_FILE}; }

}  // namespace tt::dds
