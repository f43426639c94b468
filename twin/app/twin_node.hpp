#pragma once
// The twin as a rig process over DDS (DESIGN.md §1, §3, §4): it reads ActuatorCommand and RigControl and writes
// RigDescription, RigState (what the rig's own sensors would report), TwinTruth (what only a twin knows) and
// Health. A thin adapter: the rig itself (lockstep, following, safety, sensors, settling) is tt::twin_rig.

namespace tt::twin_app {

/// tt-twin without --offline. Returns the process exit status.
int run_twin_node(int argc, char** argv);

}  // namespace tt::twin_app
