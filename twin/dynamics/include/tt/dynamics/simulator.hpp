#pragma once
// Time integration of the twin with SUNDIALS CVODE (BDF, dense direct linear solver). A Simulator owns one
// integrator and one State; it advances to a requested time and reports what happened there (slack events,
// failures) as values, never by throwing, so a periodic caller (the DDS twin process) can act on it.

#include <functional>
#include <memory>
#include <string>
#include <vector>
#include "tt/core/trajectory.hpp"
#include "tt/dynamics/dynamics.hpp"

namespace tt::dynamics {

/// The actuator command over time: piecewise linear through knots (t_k, l_k), held before the first and after
/// the last knot, or any smooth function with its derivatives. Two knots at the same time make a step.
class CommandSchedule {
 public:
  using Function = std::function<CommandSample(double t)>;

  /// Holds zero lengths; replace it before use.
  CommandSchedule() = default;
  /// Piecewise linear. Throws std::invalid_argument when times are empty, not finite, decreasing, or the
  /// sizes differ.
  CommandSchedule(std::vector<double> t, std::vector<Vec3> length);
  /// A constant command.
  [[nodiscard]] static CommandSchedule constant(const Vec3& length);
  /// From the length l0 at t0 on with a constant rate (the DDS twin's "command for the next interval").
  [[nodiscard]] static CommandSchedule ramp(double t0, const Vec3& length, const Vec3& rate);
  /// A smooth command; breakpoints are times where it or its derivatives jump (the integrator stops there).
  /// `f` must depend on t alone: a Simulator evaluates it once per t and reuses the value.
  [[nodiscard]] static CommandSchedule function(Function f, std::vector<double> breakpoints = {});

  /// The command at t. Where two pieces meet, `piece_probe` (any time strictly inside the wanted piece)
  /// picks the piece; by default the one starting at t.
  [[nodiscard]] CommandSample at(double t) const { return at(t, t); }
  [[nodiscard]] CommandSample at(double t, double piece_probe) const;
  /// Times where the command or its rate may jump, increasing.
  [[nodiscard]] const std::vector<double>& breakpoints() const { return breakpoints_; }

 private:
  std::vector<double> t_{};
  std::vector<Vec3> length_{};
  Function function_{};
  std::vector<double> breakpoints_{};
};

/// Commands that put the platform on a centroid path through the unloaded closed-form IK (paper eq. 30,
/// A = I): l_i = |r - c_i| with c_i = b_i - U_{i+1}, with its exact first and second time derivatives, each
/// length multiplied by `length_scale` (e.g. 1 + k / k_a, the servo's static feed-forward).
[[nodiscard]] CommandSchedule ik_command_schedule(const Mechanism& mechanism,
                                                  std::function<CentroidSample(double t)> centroid_path,
                                                  double length_scale = 1.0);

/// A cable whose tension crossed Mechanism::cable_tension_min, found by CVODE's root finding.
struct SlackEvent {
  double t{0.0};       ///< [s]
  int cable{0};        ///< 0..2, cable i joins p_i to p_{i+1}
  bool slack{true};    ///< true: tension fell to the minimum; false: the cable tightened again
};

struct AdvanceResult {
  enum class Status { ok, integration_failed, invalid_request };
  Status status{Status::ok};
  std::string message{};                    ///< empty when ok
  std::vector<SlackEvent> slack_events{};   ///< found during this call
  [[nodiscard]] bool ok() const { return status == Status::ok; }
};

/// Counts since construction (summed over re-initialisations).
struct SolverStatistics {
  long steps{0};
  long rhs_evaluations{0};           ///< by the integrator proper
  long jacobian_evaluations{0};
  long jacobian_rhs_evaluations{0};  ///< spent on difference-quotient Jacobians
  long root_evaluations{0};
  long error_test_failures{0};
  long nonlinear_convergence_failures{0};
  long reinitialisations{0};
  double last_step{0.0};  ///< [s]
  int last_order{0};
};

/// Everything a consumer of one output sample needs; what `tt-twin --offline` writes per line.
struct Sample {
  double t{0.0};
  Vec3 r_world{Vec3::Zero()};
  Quat q_world_platform{Quat::Identity()};  ///< normalised
  Vec3 euler_zyx{Vec3::Zero()};             ///< [psi, theta, phi] [rad]
  Vec3 v_world{Vec3::Zero()};
  Vec3 omega_body{Vec3::Zero()};
  Vec3 length{Vec3::Zero()};         ///< actuator lengths [m]
  Vec3 length_rate{Vec3::Zero()};    ///< [m/s]
  Vec3 force{Vec3::Zero()};          ///< actuator forces, + = compression [N]
  Vec3 tension{Vec3::Zero()};        ///< top-cable tensions [N]
  Vec3 spring_length{Vec3::Zero()};  ///< [m]
  double energy{0.0};                ///< mechanical_energy() [J]
  Vec3 pressure_a{Vec3::Zero()};     ///< hydraulic only [Pa]
  Vec3 pressure_b{Vec3::Zero()};     ///< hydraulic only [Pa]
  CommandSample command{};
};

/// All derived outputs at a state.
[[nodiscard]] Sample make_sample(const Model& model, const State& state, const CommandSample& command);

/// One Simulator per thread: even its const members (command(), sample()) update a cached command.
class Simulator {
 public:
  /// Throws std::invalid_argument for an invalid model or a non-finite initial state. For the rigid model the
  /// initial velocities are projected onto the commanded length rates.
  Simulator(Model model, const State& initial, CommandSchedule commands);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Replace the command from the current time on.
  void set_commands(CommandSchedule commands);
  /// The DDS twin's per-step call: from now on l_cmd(t) = length + rate (t - now), until replaced.
  void set_command(const Vec3& length, const Vec3& rate);
  /// Integrate to t (>= the current time). Stops exactly at t (never steps past it, so a command set
  /// afterwards is not pre-empted), at command breakpoints and at push window edges.
  [[nodiscard]] AdvanceResult advance_to(double t);
  /// Restart from a state (snapshot, measured state); the quaternion is normalised.
  void reset(const State& state);

  [[nodiscard]] const Model& model() const;
  [[nodiscard]] const State& state() const;
  [[nodiscard]] CommandSample command() const;  ///< at the current time
  [[nodiscard]] Sample sample() const;
  [[nodiscard]] const std::vector<SlackEvent>& slack_events() const;  ///< all since construction
  [[nodiscard]] SolverStatistics statistics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tt::dynamics
