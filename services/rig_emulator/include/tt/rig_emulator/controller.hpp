#pragma once
// The emulated hydraulic servo controller: three axes over the twin's hydraulic model (tt::dynamics, the
// controller's position loop is inside the model), driven by the holding registers of the register map and
// reporting through its input registers. No transport here: step() takes the holding-register image and
// returns the input-register image, so it is tested without a network.
//
// Axis behaviour (what a real drive does, and what the bridge relies on):
// - disabled: holds the length it had when it was disabled (target latched, rate 0);
// - enabling needs a rising edge of the ENABLE bit with no fault latched;
// - ESTOP (level) latches fault estop and holds; RESET (rising edge, ESTOP clear) clears a latched fault and
//   leaves the axis disabled;
// - a command that fails decode_command (out of range, malformed) faults every enabled axis
//   (command_rejected) and is never applied;
// - following error |target - length| > following_error_max for following_error_time, a length outside the
//   stroke by more than 5 mm, or the host heartbeat frozen for host_watchdog while enabled: fault and hold.

#include <array>
#include <cstdint>
#include <random>
#include <span>

#include "tt/dynamics/simulator.hpp"
#include "tt/modbus_map/register_map.hpp"

namespace tt::rig_emulator {

struct ControllerOptions {
  dynamics::Model model{};        ///< hydraulic
  Vec3 r_start_world{0.0, 0.0, 0.5};  ///< the platform starts at rest in equilibrium here [m]
  double following_error_max{0.02};   ///< [m]
  double following_error_time{0.05};  ///< [s]
  double host_watchdog{0.1};          ///< [s]
  double stroke_margin{0.005};        ///< [m]
  /// Transducer noise: each reported length carries a uniform integer dither in [-n, n] counts (1 um), as a
  /// real transducer's last digit does; 0 for none. Seeded, so runs repeat.
  int length_noise_counts{1};
  std::uint32_t seed{1};
};

class Controller {
 public:
  /// Throws std::invalid_argument for a non-hydraulic or invalid model, or no equilibrium at r_start_world.
  explicit Controller(ControllerOptions options);

  /// Advances the model to t (seconds since start, increasing) with the command of `holding` applied from the
  /// previous step on, and returns the input registers at t. `holding_written_t` is when the host wrote those
  /// registers (same time base; < 0: unknown, taken as the previous step's time): a new target is interpolated
  /// from that instant, so a cycle that runs late and catches up in quick steps still sees each target where
  /// the host meant it for the instant each step stands for, instead of a step ahead by the lateness.
  [[nodiscard]] modbus_map::InputImage step(double t, std::span<const std::uint16_t> holding,
                                            double holding_written_t = -1.0);

  // Fault injection (see faults.hpp).
  void freeze_sensor(int axis) { frozen_.at(static_cast<std::size_t>(axis)) = true; }
  void corrupt_sensor(int axis) { corrupt_.at(static_cast<std::size_t>(axis)) = true; }
  void stick_valve(int axis);
  void break_spring(int spring);
  /// Spring `spring` keeps the fraction 1 - loss of its stiffness.
  void weaken_spring(int spring, double loss);
  /// A point mass fixed at the centroid, added to what the platform carries [kg].
  void add_payload(double mass);
  /// The axis's cylinder leaks from now (model time t), its coefficient growing at `growth` [m^3/(s Pa) per s].
  void start_leak(int axis, double growth, double t);
  /// The axis's transducer drifts at `rate` from model time t on [m/s].
  void start_drift(int axis, double rate, double t);

  [[nodiscard]] const dynamics::Simulator& simulator() const { return sim_; }
  [[nodiscard]] const modbus_map::AxisRange& range() const { return range_; }
  [[nodiscard]] bool enabled(int axis) const { return axis_.at(static_cast<std::size_t>(axis)).enabled; }
  [[nodiscard]] modbus_map::FaultCode fault(int axis) const { return axis_.at(static_cast<std::size_t>(axis)).fault; }
  /// Commands applied while enabled since start (one per step and enabled axis); the fault tests read it.
  [[nodiscard]] long applied_commands() const { return applied_commands_; }

 private:
  struct Axis {
    bool enabled{false};
    modbus_map::FaultCode fault{modbus_map::FaultCode::none};
    std::uint16_t control_previous{0};
    double hold_length{0.0};
    double target_length{0.0};  ///< last target written by the host [m]
    double target_rate{0.0};    ///< [m/s]
    double target_t{0.0};       ///< model time it arrived [s]
    double following_since{-1.0};
    bool stuck{false};
    double stuck_length{0.0};
  };
  void latch(int axis, modbus_map::FaultCode code, const char* why);
  void hold_here(int axis);
  /// The plant goes on from its present state under another model (a fault changed the physics).
  void replace_model(const dynamics::Model& model);
  void grow_leaks(double t);
  [[nodiscard]] double drift(int axis, double t) const;

  ControllerOptions options_;
  modbus_map::AxisRange range_{};
  dynamics::Simulator sim_;
  std::array<Axis, 3> axis_{};
  std::array<bool, 3> frozen_{};
  std::array<bool, 3> corrupt_{};
  Vec3 leak_growth_{Vec3::Zero()};     ///< [m^3/(s Pa) per s]
  Vec3 leak_since_{Vec3::Zero()};      ///< [s]
  double leak_updated_t_{-1.0};        ///< when the model's leakage was last brought up to date [s]
  Vec3 drift_rate_{Vec3::Zero()};      ///< [m/s]
  Vec3 drift_since_{Vec3::Zero()};     ///< [s]
  modbus_map::InputImage last_image_{};
  std::uint16_t heartbeat_{0};
  std::uint16_t host_heartbeat_previous_{0};
  double host_heartbeat_changed_t_{0.0};
  bool failed_{false};
  long applied_commands_{0};
  std::mt19937 rng_;
};

}  // namespace tt::rig_emulator
