#pragma once
// The twin as a rig process over DDS (DESIGN.md §1, §3, §4): it reads ActuatorCommand and RigControl and writes
// RigDescription, RigState (what the rig's own sensors would report), TwinTruth (what only a twin knows) and
// Health. Safety lives here as at the bridge: stroke and speed clamps, a command timeout on the steady clock,
// e-stop, and faults that only a reset clears.

namespace tt::twin_app {

/// tt-twin without --offline. Returns the process exit status.
int run_twin_node(int argc, char** argv);

}  // namespace tt::twin_app
