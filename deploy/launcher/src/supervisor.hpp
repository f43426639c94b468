#pragma once
// Starts the processes of a deployment, prefixes their output with their names, and stops them all together:
// on SIGINT/SIGTERM, when any process dies, or when a task process finishes.

#include <filesystem>
#include <string>
#include <vector>

#include "tt/launch/deployment.hpp"

namespace tt::launch {

struct SupervisorOptions {
  std::filesystem::path bin_dir;        ///< where executables without a '/' are looked up
  double stop_grace_seconds{5.0};       ///< SIGTERM, then SIGKILL after this long
};

/// Runs the deployment to its end. Returns the launcher's exit status: 0 for a clean stop (a signal, or a
/// task that succeeded), the task's status if it failed, 1 if a non-task process died.
int run_deployment(const Deployment& deployment, const SupervisorOptions& options);

}  // namespace tt::launch
