// tt-twin as a real process over the `local` profile in sim time, each test in its own DDS domain (70..79). The
// test plays tt-ik and the operator: it writes ActuatorCommands and RigControls and reads tt-twin's RigState and
// TwinTruth. The oracle for the physics is an offline tt::dynamics::Simulator run of the same commands in this
// process; the oracle for the safety rules is the rule itself (issue 3 item 4, DESIGN.md §4). Every wait is
// bounded; the child is stopped when a test ends.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>

#include "child_process.hpp"
#include "temp_file.hpp"
#include "exit_status.hpp"
#include "tt/core/rest.hpp"
#include "tt/convert/vector.hpp"
#include "tt/core/kinematics.hpp"
#include "tt/core/mechanism_file.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/dynamics/simulator.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

using namespace std::chrono_literals;
using SteadyClock = std::chrono::steady_clock;
using tt::Vec3;
using tt::convert::to_array;
using tt::convert::to_eigen;

constexpr double kPeriod = 0.002;  // the planner's setpoint period [s]
const Vec3 kStart{0.0, 0.0, 0.5};  // tt-twin's default start

std::int64_t to_ns(double t) { return std::llround(t * 1e9); }

using tt::test::exited_with;

// The twin's model with its default options (servo actuators, paper rig, no gravity), as the oracle builds it.
tt::dynamics::Model default_model() { return tt::dynamics::Model{}; }

// The twin's state at start-up and its first hold, computed as tt-twin documents them.
struct StartUp {
  tt::dynamics::State state;
  Vec3 hold;    ///< the first held command
  Vec3 length;  ///< the actuator lengths at rest there
};
StartUp start_up(const tt::dynamics::Model& model) {
  Vec3 force;
  StartUp s{tt::dynamics::equilibrium_state(model, kStart, &force), Vec3::Zero(), Vec3::Zero()};
  s.hold = tt::dynamics::holding_command(model, s.state, force);
  s.length = tt::dynamics::Simulator(model, s.state, tt::dynamics::CommandSchedule::constant(s.hold)).sample().length;
  return s;
}

// tt-twin in `domain` (sim time, local profile), and this process's ends of its topics.
class TwinUnderTest {
 public:
  explicit TwinUnderTest(int domain, std::vector<std::string> extra_args = {})
      : child_(args(domain, std::move(extra_args)),
               {{"TT_DDS_PROFILE_FILE", TT_LOCAL_PROFILE},
                {"TT_DDS_PROFILE", "tt_local"},
                {"TT_LOG_LEVEL", "info"},
                {"TT_MECHANISM_FILE", ""},
                {"TT_TIME_BASE", "sim"}},
               "tt_twin_dds_test_" + std::to_string(domain) + ".log"),
        participant_({.profile_file = TT_LOCAL_PROFILE, .profile = "tt_local", .domain_id = domain}, "twin-test"),
        commands_(participant_, std::string(tt::topics::kActuatorCommand)),
        control_(participant_, std::string(tt::topics::kRigControl)),
        states_(participant_, std::string(tt::topics::kRigState)),
        truths_(participant_, std::string(tt::topics::kTwinTruth)) {}

  // SIGTERM: tt-twin stops cleanly with status 0.
  ~TwinUnderTest() { EXPECT_TRUE(exited_with(child_.stop(), 0)) << child_.output(); }
  TwinUnderTest(const TwinUnderTest&) = delete;
  TwinUnderTest& operator=(const TwinUnderTest&) = delete;

  // tt-twin's readers and writers are matched with ours, and it has published its first state.
  [[nodiscard]] bool connected() {
    return commands_.wait_for_readers(1, 20s) && control_.wait_for_readers(1, 20s) && states_.wait_for_writers(1, 20s) &&
           truths_.wait_for_writers(1, 20s) && wait_state([](const tt::RigState&) { return true; }, 10s);
  }

  std::uint64_t command(double t, const Vec3& length, const Vec3& rate) {
    tt::ActuatorCommand c;
    c.header().stamp_ns(to_ns(t));
    c.length_commanded(to_array(length));
    c.length_rate_commanded(to_array(rate));
    EXPECT_TRUE(commands_.write(c));
    return commands_.last_seq();
  }

  void control(tt::RigRequest request) {
    tt::RigControl c;
    c.request(request);
    c.reason("twin_process_test");
    EXPECT_TRUE(control_.write(c));
  }

  // Takes what arrived; the latest RigState and every TwinTruth by stamp.
  void poll() {
    states_.take_all([this](const tt::RigState& s, const auto&) { state = s; ++states_seen; });
    truths_.take_all([this](const tt::TwinTruth& t, const auto&) { truth.emplace(t.header().stamp_ns(), t); });
  }

  // Polls until pred(latest state) holds, a new state having arrived since the call; false on timeout.
  bool wait_state(const std::function<bool(const tt::RigState&)>& pred, std::chrono::milliseconds timeout = 5s) {
    const auto deadline = SteadyClock::now() + timeout;
    const std::uint64_t before = states_seen;
    for (;;) {
      poll();
      if (state && states_seen > before && pred(*state)) return true;
      if (SteadyClock::now() >= deadline) return false;
      std::this_thread::sleep_for(200us);
    }
  }

  // A command at t, then the twin's answer: the RigState stamped t (sim-time lockstep).
  bool step(double t, const Vec3& length, const Vec3& rate) {
    command(t, length, rate);
    return wait_state([&](const tt::RigState& s) { return s.header().stamp_ns() == to_ns(t); });
  }

  // Sim time: after a fault the twin publishes it, then integrates the held plant's settling and runs its
  // estimator on; its clock is then ahead of the fault's instant. The instant of that next state [s].
  std::optional<double> settled_after(double t_fault) {
    if (!wait_state([&](const tt::RigState& s) { return s.header().stamp_ns() > to_ns(t_fault); }, 3s)) return std::nullopt;
    return static_cast<double>(state->header().stamp_ns()) * 1e-9;
  }

  bool mode_becomes(tt::RigMode mode) {
    return wait_state([mode](const tt::RigState& s) { return s.mode() == mode; });
  }

  // The TwinTruth stamped t (best effort, so it may come a little after the RigState of that stamp).
  std::optional<tt::TwinTruth> truth_at(double t, std::chrono::milliseconds timeout = 2s) {
    const auto deadline = SteadyClock::now() + timeout;
    for (;;) {
      poll();
      if (auto it = truth.find(to_ns(t)); it != truth.end()) return it->second;
      if (SteadyClock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(200us);
    }
  }

  tt::test::ChildProcess& child() { return child_; }

  std::optional<tt::RigState> state;
  std::uint64_t states_seen{0};
  std::map<std::int64_t, tt::TwinTruth> truth;

 private:
  static std::vector<std::string> args(int domain, std::vector<std::string> extra) {
    std::vector<std::string> a{TT_TWIN_EXECUTABLE, "--domain", std::to_string(domain), "--time-base", "sim"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }

  tt::test::ChildProcess child_;
  tt::dds::Participant participant_;
  tt::dds::Writer<tt::ActuatorCommandPubSubType> commands_;
  tt::dds::Writer<tt::RigControlPubSubType> control_;
  tt::dds::Reader<tt::RigStatePubSubType> states_;
  tt::dds::Reader<tt::TwinTruthPubSubType> truths_;
};

double max_abs(const Vec3& v) { return v.cwiseAbs().maxCoeff(); }

// Minimum-jerk blend 0 -> 1 over [0, 1], at rest at both ends.
double blend(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}

// --- (a) the transport does not change the physics --------------------------------------------------------

// Tolerances of the comparison with the independent schedule run.
struct Agreement {
  double position;  ///< centroid and actuator lengths [m]
  double velocity;  ///< [m/s]
  double tension;   ///< [N]
};

void lockstep_equals_offline(int domain, tt::ActuatorKind actuator, const Agreement& tol) {
  tt::dynamics::Model model = default_model();
  model.actuator.kind = actuator;
  const StartUp start = start_up(model);
  // A 2 ms command stream like tt-ik's: from the start-up hold to the lengths of another centroid and back
  // out to a third, each command's rate the slope to the next, so that its first-order hold is the piecewise
  // linear command through the knots; the stream ends at rest.
  const Vec3 l_b = tt::inverse_kinematics(model.mechanism, Vec3(0.06, -0.04, 0.55)).length;
  const Vec3 l_c = tt::inverse_kinematics(model.mechanism, Vec3(-0.05, 0.03, 0.46)).length;
  const double t0 = 0.1, move = 0.3;
  auto length_at = [&](double t) -> Vec3 {
    if (t < t0 + move) return start.hold + blend((t - t0) / move) * (l_b - start.hold);
    return l_b + blend((t - t0 - move) / move) * (l_c - l_b);
  };
  const int n = static_cast<int>(std::lround(2.0 * move / kPeriod)) + 25;  // 50 ms at rest at the end
  std::vector<double> t_knot{0.0};
  std::vector<Vec3> l_knot{start.hold};
  for (int k = 0; k <= n; ++k) {
    t_knot.push_back(t0 + k * kPeriod);
    l_knot.push_back(length_at(t_knot.back()));
  }

  TwinUnderTest twin(domain, {"--actuator", tt::to_string(actuator)});
  ASSERT_TRUE(twin.connected()) << twin.child().output();
  twin.control(tt::RIG_REQUEST_ENABLE);
  ASSERT_TRUE(twin.mode_becomes(tt::RIG_MODE_ENABLED)) << twin.child().output();

  // Oracle 1: the same per-command calls as the twin makes (Simulator::set_command at each stamp): the
  // published state must be this one to round-off, whatever DDS did on the way.
  tt::dynamics::Simulator stepwise(model, start.state, tt::dynamics::CommandSchedule::constant(start.hold));
  // Oracle 2: an independent integration of the piecewise-linear command as one schedule (CVODE stops at
  // the knots instead of being re-primed by set_command): agreement within the integrator's tolerance.
  tt::dynamics::Simulator schedule(model, start.state, tt::dynamics::CommandSchedule(t_knot, l_knot));

  double worst_stepwise = 0.0, worst_r = 0.0, worst_l = 0.0, worst_v = 0.0, worst_tension = 0.0;
  for (std::size_t k = 1; k < t_knot.size(); ++k) {
    const double t = t_knot[k];
    const Vec3 rate = k + 1 < t_knot.size() ? Vec3((l_knot[k + 1] - l_knot[k]) / kPeriod) : Vec3::Zero();
    const std::uint64_t seq = twin.command(t, l_knot[k], rate);
    ASSERT_TRUE(twin.wait_state([&](const tt::RigState& s) { return s.header().stamp_ns() == to_ns(t); }))
        << "no RigState stamped " << t << "\n" << twin.child().output();
    EXPECT_EQ(twin.state->last_command_seq(), seq);
    EXPECT_EQ(twin.state->mode(), tt::RIG_MODE_ENABLED) << twin.state->fault_text();
    const std::optional<tt::TwinTruth> truth = twin.truth_at(t);
    ASSERT_TRUE(truth) << "no TwinTruth stamped " << t;

    // The twin integrates to the stamp it received, t in whole nanoseconds; 1e-17 s elsewhere would change
    // CVODE's step sequence and with it the result at the integrator's tolerance.
    ASSERT_TRUE(stepwise.advance_to(static_cast<double>(to_ns(t)) * 1e-9).ok());
    stepwise.set_command(l_knot[k], rate);
    ASSERT_TRUE(schedule.advance_to(t).ok());
    const tt::dynamics::Sample a = stepwise.sample(), b = schedule.sample();

    const Vec3 r = to_eigen(truth->position_base()), l = to_eigen(truth->actuator_length());
    worst_stepwise = std::max({worst_stepwise, max_abs(r - a.r_world), max_abs(l - a.length),
                               max_abs(to_eigen(truth->velocity_base()) - a.v_world),
                               max_abs(to_eigen(truth->actuator_force()) - a.force) * 1e-3});
    worst_r = std::max(worst_r, max_abs(r - b.r_world));
    worst_l = std::max(worst_l, max_abs(l - b.length));
    worst_v = std::max(worst_v, max_abs(to_eigen(truth->velocity_base()) - b.v_world));
    worst_tension = std::max(worst_tension, max_abs(to_eigen(truth->cable_tension()) - b.tension));
    // What the rig's sensors report (no noise configured) is the truth.
    ASSERT_EQ(to_eigen(twin.state->length_measured()), l);
  }
  // Same calls, same arithmetic: only round-off separates them.
  EXPECT_LT(worst_stepwise, 1e-12);
  EXPECT_LT(worst_r, tol.position);
  EXPECT_LT(worst_l, tol.position);
  EXPECT_LT(worst_v, tol.velocity);
  EXPECT_LT(worst_tension, tol.tension);
  std::printf("%s: max deviation from the schedule run %.2e m, %.2e m/s, %.2e N\n", tt::to_string(actuator).c_str(),
              std::max(worst_r, worst_l), worst_v, worst_tension);
  // The motion was real: the centroid moved by centimetres.
  const std::optional<tt::TwinTruth> last = twin.truth_at(t_knot.back());
  ASSERT_TRUE(last);
  EXPECT_GT((to_eigen(last->position_base()) - kStart).norm(), 0.03);
}

TEST(TwinProcess, LockstepServoStatesEqualAnOfflineRunOfTheSameCommands) {
  // The integrator's default tolerances (rtol 1e-7, atol 1e-10 m) over this 0.65 s run give global errors of
  // a few 1e-10 m (measured 6e-10 m, 6e-8 m/s, 6e-5 N); the bounds leave a factor of 10 or more. The tensions
  // (~50 N) carry k_a = 1e5 N/m times the length error through the actuator forces.
  lockstep_equals_offline(70, tt::ActuatorKind::servo, {1e-8, 1e-6, 1e-2});
}

TEST(TwinProcess, LockstepHydraulicStatesEqualAnOfflineRunOfTheSameCommands) {
  // Measured 8e-10 m, 4e-8 m/s, 4e-4 N (the oil column, ~1e6 N/m per cylinder, in the forces).
  lockstep_equals_offline(76, tt::ActuatorKind::hydraulic, {1e-8, 1e-6, 1e-2});
}

// --- (b) command timeout ------------------------------------------------------------------------------------

TEST(TwinProcess, CommandsStoppingWhileMovingFaultWithinTheTimeoutAndOnlyResetClearsIt) {
  const tt::dynamics::Model model = default_model();
  const StartUp start = start_up(model);
  constexpr double kTimeout = 0.2;
  TwinUnderTest twin(71, {"--command-timeout", "0.2"});
  ASSERT_TRUE(twin.connected()) << twin.child().output();
  twin.control(tt::RIG_REQUEST_ENABLE);
  ASSERT_TRUE(twin.mode_becomes(tt::RIG_MODE_ENABLED));

  // A stream that ends at rest is no fault, however long the silence; nor one whose last command still
  // follows the platform's settling sway (tt-ik's last command after eq. 31 has 1.3e-3 m/s).
  ASSERT_TRUE(twin.step(0.1, start.hold, Vec3::Zero()));
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(3 * kTimeout * 1000)));
  twin.poll();
  EXPECT_EQ(twin.state->mode(), tt::RIG_MODE_ENABLED) << twin.state->fault_text();
  const std::uint64_t swaying = twin.command(0.15, start.hold, Vec3(0.002, -0.002, 0.001));
  ASSERT_TRUE(twin.wait_state([&](const tt::RigState& s) { return s.last_command_seq() == swaying; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(3 * kTimeout * 1000)));
  twin.poll();
  EXPECT_EQ(twin.state->mode(), tt::RIG_MODE_ENABLED) << twin.state->fault_text();

  // A stream that stops while moving faults after the timeout, not before and not much later.
  const Vec3 rate(0.01, -0.01, 0.0);
  const std::uint64_t moving = twin.command(0.2, start.hold, rate);
  const auto sent = SteadyClock::now();
  ASSERT_TRUE(twin.wait_state([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_FAULT; }, 3s));
  const double after = std::chrono::duration<double>(SteadyClock::now() - sent).count();

  // The swaying stream's rate was zeroed at the timeout, while the twin's clock stood at 0.15 s: from there
  // to the next command (0.2 s) the twin held the length instead of ramping the sway on. Oracle: the same
  // calls on an offline Simulator, with and without the hold (the clock stands still in sim time, so every
  // state since carries stamp 0.2 and the lengths integrated up to it).
  {
    const Vec3 sway(0.002, -0.002, 0.001);
    auto offline_length = [&](bool held) {
      tt::dynamics::Simulator sim(model, start.state, tt::dynamics::CommandSchedule::constant(start.hold));
      EXPECT_TRUE(sim.advance_to(static_cast<double>(to_ns(0.1)) * 1e-9).ok());
      sim.set_command(start.hold, Vec3::Zero());
      EXPECT_TRUE(sim.advance_to(static_cast<double>(to_ns(0.15)) * 1e-9).ok());
      sim.set_command(start.hold, sway);
      if (held) sim.set_command(sim.command().length, Vec3::Zero());
      EXPECT_TRUE(sim.advance_to(static_cast<double>(to_ns(0.2)) * 1e-9).ok());
      return Vec3(sim.sample().length);
    };
    const Vec3 l_held = offline_length(true), l_ramped = offline_length(false);
    ASSERT_EQ(twin.state->header().stamp_ns(), to_ns(0.2));
    const Vec3 l_twin = to_eigen(twin.state->length_measured());
    EXPECT_LT(max_abs(l_twin - l_held), 1e-9) << "held " << l_held.transpose() << ", twin " << l_twin.transpose();
    // The check has teeth: ramping the sway on for those 50 ms would have moved the actuators measurably.
    EXPECT_GT(max_abs(l_ramped - l_held), 1e-5) << "ramped " << l_ramped.transpose();
    std::printf("sway held at the timeout: twin %.2e m from the held run, %.2e m from the ramped one\n",
                max_abs(l_twin - l_held), max_abs(l_twin - l_ramped));
  }
  EXPECT_GE(after, kTimeout);
  EXPECT_LE(after, kTimeout + 0.15);  // the watchdog runs every 10 ms; DDS and scheduling add the rest
  EXPECT_TRUE(twin.state->fault_flags() & tt::RIG_FAULT_COMMAND_TIMEOUT) << twin.state->fault_flags();
  EXPECT_FALSE(twin.state->fault_text().empty());
  EXPECT_EQ(twin.state->last_command_seq(), moving);

  // FAULT holds: later commands are not applied (they only advance the twin's time), and the moving
  // command's ramp stopped (1 s more of it would be 1 cm), so the actuators stay where they were.
  const std::optional<double> settled = twin.settled_after(0.2);
  ASSERT_TRUE(settled) << "no state after the settling";
  const double t_later = *settled + 1.0;
  ASSERT_TRUE(twin.step(t_later, start.hold + Vec3(0.05, 0.05, 0.05), Vec3::Zero()));
  EXPECT_EQ(twin.state->mode(), tt::RIG_MODE_FAULT);
  EXPECT_EQ(twin.state->last_command_seq(), moving);
  const std::optional<tt::TwinTruth> held = twin.truth_at(t_later);
  ASSERT_TRUE(held);
  EXPECT_EQ(to_eigen(held->actuator_length()), to_eigen(twin.state->length_measured()));
  EXPECT_LT(max_abs(to_eigen(held->actuator_length()) - start.length), 1e-6);

  // ENABLE from FAULT is refused with a reason in the log; the rig stays in FAULT.
  twin.control(tt::RIG_REQUEST_ENABLE);
  ASSERT_TRUE(twin.step(t_later + 0.1, start.hold, Vec3::Zero()));
  EXPECT_EQ(twin.state->mode(), tt::RIG_MODE_FAULT);
  EXPECT_EQ(twin.state->last_command_seq(), moving);
  const auto deadline = SteadyClock::now() + 2s;
  while (twin.child().output().find("reset first") == std::string::npos && SteadyClock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  EXPECT_NE(twin.child().output().find("reset first"), std::string::npos) << twin.child().output();

  // RESET clears the fault into DISABLED (never ENABLED by itself); then ENABLE works again.
  twin.control(tt::RIG_REQUEST_RESET);
  ASSERT_TRUE(twin.mode_becomes(tt::RIG_MODE_DISABLED));
  EXPECT_EQ(twin.state->fault_flags(), 0u);
  EXPECT_TRUE(twin.state->fault_text().empty());
  twin.control(tt::RIG_REQUEST_ENABLE);
  ASSERT_TRUE(twin.mode_becomes(tt::RIG_MODE_ENABLED));
  const std::uint64_t again = twin.command(t_later + 0.2, start.hold, Vec3::Zero());
  ASSERT_TRUE(twin.wait_state([&](const tt::RigState& s) { return s.last_command_seq() == again; }));
}

// --- (c) e-stop -------------------------------------------------------------------------------------------

TEST(TwinProcess, EstopHoldsWhereTheRigStoodAndRefusesCommandsUntilReset) {
  const tt::dynamics::Model model = default_model();
  const StartUp start = start_up(model);
  TwinUnderTest twin(72);
  ASSERT_TRUE(twin.connected()) << twin.child().output();
  twin.control(tt::RIG_REQUEST_ENABLE);
  ASSERT_TRUE(twin.mode_becomes(tt::RIG_MODE_ENABLED));

  // Move the actuators by 2 cm at 0.1 m/s, 2 ms commands, then e-stop mid-way of a second move.
  const Vec3 rate(0.1, 0.1, -0.1);
  double t = 0.1;
  std::uint64_t last = 0;
  for (int k = 0; k < 100; ++k, t += kPeriod) {
    last = twin.command(t, start.hold + rate * (t - 0.1), rate);
    ASSERT_TRUE(twin.wait_state([&](const tt::RigState& s) { return s.header().stamp_ns() == to_ns(t); }));
  }
  const double t_stop = t - kPeriod;
  const Vec3 commanded_at_stop = start.hold + rate * (t_stop - 0.1);
  twin.control(tt::RIG_REQUEST_ESTOP);
  ASSERT_TRUE(twin.mode_becomes(tt::RIG_MODE_ESTOP));
  EXPECT_TRUE(twin.state->fault_flags() & tt::RIG_FAULT_ESTOP);
  EXPECT_EQ(twin.state->last_command_seq(), last);
  // Sim time: the twin reports the e-stop at once, then integrates the held plant's settling, so its next
  // state is ahead of the last command by that settling and the estimator's run after it (at most their 120 s
  // and 2 s caps), with the platform at rest (a quarter of the planner's rest) and the estimate dynamic.
  ASSERT_TRUE(twin.wait_state([&](const tt::RigState& s) { return s.header().stamp_ns() > to_ns(t_stop); }, 3s));
  const double t_settled = static_cast<double>(twin.state->header().stamp_ns()) * 1e-9;
  EXPECT_GT(t_settled, t_stop);
  EXPECT_LE(t_settled, t_stop + 122.0 + 1e-9);
  EXPECT_EQ(twin.state->pose_estimate_kind(), tt::POSE_ESTIMATE_DYNAMIC);
  const std::optional<tt::TwinTruth> settled = twin.truth_at(t_settled);
  ASSERT_TRUE(settled);
  EXPECT_LT(to_eigen(settled->velocity_base()).norm(), tt::RestThresholds{}.speed / 4);
  EXPECT_LT(to_eigen(settled->angular_velocity_body()).norm(), tt::RestThresholds{}.angular_speed / 4);
  t = t_settled;

  // Commands keep coming (as they would from a planner that has not noticed yet): none is applied, and the
  // actuators stay at the held command: where the ramp stood at the e-stop, not further along it.
  for (int k = 0; k < 20; ++k) {
    t += 0.05;
    ASSERT_TRUE(twin.step(t, start.hold + rate * (t - 0.1), rate));
    EXPECT_EQ(twin.state->mode(), tt::RIG_MODE_ESTOP);
    EXPECT_EQ(twin.state->last_command_seq(), last);
  }
  const std::optional<tt::TwinTruth> held = twin.truth_at(t);
  ASSERT_TRUE(held);
  // The servo at rest sits f / k_a (about 1 mm) short of its command; the ramp would have gone on by 10 cm.
  EXPECT_LT(max_abs(to_eigen(held->actuator_length()) - (commanded_at_stop + (start.length - start.hold))), 2e-4);
  // At rest: what the platform's residual sway leaves of the lengths' rate through the servo's compliance.
  EXPECT_LT(max_abs(to_eigen(held->actuator_length_rate())), 5e-3);

  twin.control(tt::RIG_REQUEST_ENABLE);  // refused: reset first
  ASSERT_TRUE(twin.step(t + 0.01, commanded_at_stop, Vec3::Zero()));
  EXPECT_EQ(twin.state->mode(), tt::RIG_MODE_ESTOP);
  twin.control(tt::RIG_REQUEST_RESET);
  ASSERT_TRUE(twin.mode_becomes(tt::RIG_MODE_DISABLED));
  EXPECT_EQ(twin.state->fault_flags(), 0u);
}

// --- (d) limits ---------------------------------------------------------------------------------------------

TEST(TwinProcess, CommandOutsideTheStrokeOrSpeedLimitIsClampedFlaggedAndNeverApplied) {
  // The paper rig with a slow actuator (0.2 m/s): a 2 m/s rate stopping at once would slacken the cables
  // (tension k D = 50 N on a 2 kg plate), a fault of its own, before the clamp could be seen.
  tt::dynamics::Model model = default_model();
  model.mechanism.actuator.speed_max = 0.2;
  const tt::test::TempFile rig_file("tt_twin_dds_test_slow_rig", ".json");
  const std::filesystem::path& rig = rig_file.path();
  std::ofstream(rig) << tt::mechanism_to_json(model.mechanism);
  const StartUp start = start_up(model);
  const tt::ActuatorLimits& limits = model.mechanism.actuator;
  TwinUnderTest twin(73, {"--mechanism", rig.string()});
  ASSERT_TRUE(twin.connected()) << twin.child().output();
  twin.control(tt::RIG_REQUEST_ENABLE);
  ASSERT_TRUE(twin.mode_becomes(tt::RIG_MODE_ENABLED));

  // A rate over speed_max is clamped to it: 0.2 s of a 1 m/s command moves 4 cm, not 20 cm. All three
  // together: a vertical translation, in equilibrium all the way.
  const std::optional<tt::TwinTruth> before = twin.truth_at(0.0);
  ASSERT_TRUE(before);
  const std::uint64_t fast = twin.command(0.1, start.hold, Vec3::Constant(1.0));
  ASSERT_TRUE(twin.wait_state([&](const tt::RigState& s) { return s.last_command_seq() == fast; }));
  EXPECT_TRUE(twin.state->clamped());
  constexpr double kWindow = 0.2;
  const Vec3 raised = start.hold + Vec3::Constant(limits.speed_max * kWindow);
  ASSERT_TRUE(twin.step(0.1 + kWindow, raised, Vec3::Zero()));
  ASSERT_EQ(twin.state->mode(), tt::RIG_MODE_ENABLED) << twin.state->fault_text();
  EXPECT_FALSE(twin.state->clamped());  // the last command was within the limits
  // The servo follows the clamped ramp, lagging it by about c_a / k_a = 6 ms (1.2 mm).
  const double moved = twin.truth_at(0.1 + kWindow)->actuator_length()[0] - before->actuator_length()[0];
  EXPECT_NEAR(moved, limits.speed_max * kWindow, 2e-3);
  ASSERT_TRUE(twin.step(0.5, raised, Vec3::Zero()));  // at rest there

  // All three actuators ramped out at 0.2 m/s (a vertical translation: equilibrium all the way) and on for
  // 0.3 s past the stroke end, as an IK that does not check its limits would command: clamped at the end.
  const Vec3 rate = Vec3::Constant(0.2);
  const double t0 = 0.6, t_end = t0 + (limits.length_max - raised.minCoeff()) / 0.2 + 0.3;
  double peak = 0.0;
  int clamped = 0;
  for (double t = t0; t < t_end; t += kPeriod) {
    const Vec3 length = raised + rate * (t - t0);
    const std::uint64_t seq = twin.command(t, length, rate);
    ASSERT_TRUE(twin.wait_state([&](const tt::RigState& s) { return s.header().stamp_ns() == to_ns(t); }));
    EXPECT_EQ(twin.state->clamped(), length.maxCoeff() > limits.length_max) << t;
    clamped += twin.state->clamped() ? 1 : 0;
    EXPECT_EQ(twin.state->last_command_seq(), seq);  // applied, clamped
    ASSERT_EQ(twin.state->mode(), tt::RIG_MODE_ENABLED) << twin.state->fault_text();  // a clamp is no fault
    const std::optional<tt::TwinTruth> truth = twin.truth_at(t);
    ASSERT_TRUE(truth);
    peak = std::max(peak, to_eigen(truth->actuator_length()).maxCoeff());
  }
  EXPECT_GT(clamped, 100);
  // The servo reaches the stroke end (short of it by its deflection under load) and never passes it by more
  // than its overshoot (it is overdamped: none) plus the 1 mm the twin allows before a stroke fault.
  EXPECT_LE(peak, limits.length_max + 1e-3);
  EXPECT_GT(peak, limits.length_max - 5e-3);
}

TEST(TwinProcess, NonFiniteCommandIsRefusedAndFaultsWithoutMoving) {
  const tt::dynamics::Model model = default_model();
  const StartUp start = start_up(model);
  TwinUnderTest twin(74);
  ASSERT_TRUE(twin.connected()) << twin.child().output();
  twin.control(tt::RIG_REQUEST_ENABLE);
  ASSERT_TRUE(twin.mode_becomes(tt::RIG_MODE_ENABLED));
  const std::uint64_t good = twin.command(0.1, start.hold, Vec3::Zero());
  ASSERT_TRUE(twin.wait_state([&](const tt::RigState& s) { return s.last_command_seq() == good; }));
  ASSERT_TRUE(twin.step(0.2, Vec3(std::numeric_limits<double>::quiet_NaN(), 0.9, 0.9), Vec3::Zero()));
  EXPECT_EQ(twin.state->mode(), tt::RIG_MODE_FAULT);
  EXPECT_TRUE(twin.state->fault_flags() & tt::RIG_FAULT_INTERNAL);
  EXPECT_EQ(twin.state->last_command_seq(), good);
  const std::optional<double> settled = twin.settled_after(0.2);
  ASSERT_TRUE(settled) << "no state after the settling";
  const double t_later = *settled + 1.0;
  ASSERT_TRUE(twin.step(t_later, start.hold, Vec3::Zero()));
  const std::optional<tt::TwinTruth> truth = twin.truth_at(t_later);
  ASSERT_TRUE(truth);
  EXPECT_LT(max_abs(to_eigen(truth->actuator_length()) - start.length), 1e-9);
  // A stamp far in the future (a wall-time stamp into a sim-time twin) is refused, not integrated for years.
  const std::uint64_t far = twin.command(1.7e9, start.hold, Vec3::Zero());
  (void)far;
  ASSERT_TRUE(twin.step(t_later + 0.1, start.hold, Vec3::Zero()));
  EXPECT_EQ(twin.state->header().stamp_ns(), to_ns(t_later + 0.1));
}

// --- (e) disabled ---------------------------------------------------------------------------------------------

TEST(TwinProcess, DisabledRigRefusesCommandsAndHoldsItsLengths) {
  const tt::dynamics::Model model = default_model();
  const StartUp start = start_up(model);
  TwinUnderTest twin(75);  // starts DISABLED, like hardware
  ASSERT_TRUE(twin.connected()) << twin.child().output();
  EXPECT_EQ(twin.state->mode(), tt::RIG_MODE_DISABLED);
  const Vec3 elsewhere = start.hold + Vec3(0.05, -0.05, 0.03);
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.1 + 0.1 * k;
    ASSERT_TRUE(twin.step(t, elsewhere, Vec3(0.1, 0.0, 0.0)));
    EXPECT_EQ(twin.state->mode(), tt::RIG_MODE_DISABLED);
    EXPECT_EQ(twin.state->last_command_seq(), 0u);
    EXPECT_FALSE(twin.state->clamped());
    const std::optional<tt::TwinTruth> truth = twin.truth_at(t);
    ASSERT_TRUE(truth);
    // Equilibrium held: only the integrator's error control (atol 1e-10 m) moves it; applying the command
    // would have moved it by centimetres.
    EXPECT_LT(max_abs(to_eigen(truth->actuator_length()) - start.length), 1e-8);
    EXPECT_LT((to_eigen(truth->position_base()) - kStart).norm(), 1e-8);
  }
  // DISABLE -> ENABLE and the same command is applied.
  twin.control(tt::RIG_REQUEST_ENABLE);
  ASSERT_TRUE(twin.mode_becomes(tt::RIG_MODE_ENABLED));
  const std::uint64_t seq = twin.command(1.2, start.hold, Vec3::Zero());
  ASSERT_TRUE(twin.wait_state([&](const tt::RigState& s) { return s.last_command_seq() == seq; }));
}

// --- sensor noise ---------------------------------------------------------------------------------------------

TEST(TwinProcess, SensorNoiseIsOnRigStateOnlyWithTheConfiguredDeviation) {
  const tt::dynamics::Model model = default_model();
  const StartUp start = start_up(model);
  constexpr double kSigma = 1e-4;
  TwinUnderTest twin(77, {"--sensor-noise-length", "1e-4", "--seed", "7"});
  ASSERT_TRUE(twin.connected()) << twin.child().output();
  // Disabled, at rest: the truth stays at the start lengths, the measurement scatters around it.
  std::vector<double> error;
  for (int k = 1; k <= 200; ++k) {
    const double t = 0.01 * k;
    ASSERT_TRUE(twin.step(t, start.hold, Vec3::Zero()));
    const std::optional<tt::TwinTruth> truth = twin.truth_at(t);
    ASSERT_TRUE(truth);
    ASSERT_LT(max_abs(to_eigen(truth->actuator_length()) - start.length), 1e-8);  // never noisy
    const Vec3 e = to_eigen(twin.state->length_measured()) - to_eigen(truth->actuator_length());
    error.insert(error.end(), e.data(), e.data() + 3);
  }
  double mean = 0.0, square = 0.0;
  for (const double e : error) mean += e / static_cast<double>(error.size());
  for (const double e : error) square += (e - mean) * (e - mean) / static_cast<double>(error.size() - 1);
  // 600 samples: the sample deviation within 10 % of sigma (3.5 standard errors of 2.9 %), the mean within 5
  // standard errors (sigma / sqrt(600) = 4e-6 m) of zero. The seed is fixed, so the outcome is too.
  EXPECT_NEAR(std::sqrt(square), kSigma, 0.1 * kSigma);
  EXPECT_LT(std::abs(mean), 5.0 * kSigma / std::sqrt(600.0));
}

}  // namespace
