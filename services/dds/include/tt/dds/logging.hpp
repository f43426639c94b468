#pragma once
// One spdlog logger per process, on stderr (stdout stays free for the data output of CLI tools).

#include <memory>
#include <string_view>

#include <spdlog/logger.h>

namespace tt {

/// Creates the process's logger, named after the process, writing to stderr with timestamps, and makes it
/// spdlog's default logger (so spdlog::info() in library code lands there too). The level comes from the
/// environment variable TT_LOG_LEVEL (trace, debug, info, warn, error, critical, off; default info); an
/// unknown level is a configuration error (std::invalid_argument). Fast DDS's own log (by default printed
/// to stdout) is rerouted to this logger, warnings and errors only. Calling it again with the same name
/// returns the same logger.
std::shared_ptr<spdlog::logger> make_process_logger(std::string_view process_name);

}  // namespace tt
