#pragma once
// tt-twin --shadow: the twin beside a running rig (DESIGN.md §9). It reads the rig's tt/ik/command and
// tt/rig/state and writes, under its topic prefix, RigState (its prediction for each measurement, stamped as
// the measurement), TwinTruth (its plant) and RigDescription, and Health. A thin adapter of
// tt::twin_rig::ShadowTwin.

#include <string>

#include "tt/dds/node.hpp"
#include "tt/dynamics/model.hpp"

namespace tt::twin_app {

struct ShadowOptions {
  dynamics::Model model{};
  std::string prefix;           ///< non-empty: the shadow's topics are P/tt/...
  double resync_period{0.0};    ///< [s]; 0: only at start and at each enable
  double command_timeout{0.2};  ///< the rig's, and described in its RigDescription as the twin's [s]
  bool wall_time{true};         ///< the rig runs in wall time: its commands go through rig::CommandFollower
};

/// Serves until SIGINT/SIGTERM. Throws std::invalid_argument for an empty prefix (the shadow would publish on
/// the rig's own topics).
void run_shadow_node(dds::Node& node, const ShadowOptions& options);

}  // namespace tt::twin_app
