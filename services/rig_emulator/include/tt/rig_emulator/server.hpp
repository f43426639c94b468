#pragma once
// The Modbus/TCP side of tt-rig-emulator: a libmodbus server on 127.0.0.1 serving one register mapping to any
// number of clients (select loop), with the connection faults (refuse, drop, latency) applied here, and the
// controller cycle on its own thread at a fixed rate on the steady clock.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <vector>

#include "tt/rig_emulator/controller.hpp"
#include "tt/rig_emulator/faults.hpp"

namespace tt::rig_emulator {

struct ServerOptions {
  int port{1502};               ///< 0: the system picks one (printed on stdout)
  double cycle_period{1e-3};    ///< controller cycle [s]
  std::vector<Fault> faults{};
  /// Called on the controller cycle's thread after every step with the instant the step stands for (the
  /// server's start plus the model time) and the plant's true state; must not block (the test rig's truth).
  std::function<void(std::chrono::steady_clock::time_point, const dynamics::Sample&)> on_step{};
};

/// Runs until `stop` becomes true. Prints "listening 127.0.0.1:PORT" on stdout once the socket listens.
/// Throws std::runtime_error when the socket cannot be set up.
void serve(Controller& controller, const ServerOptions& options, const std::atomic<bool>& stop);

}  // namespace tt::rig_emulator
