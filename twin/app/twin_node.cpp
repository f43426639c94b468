#include "twin_node.hpp"

#include <cmath>
#include <cstdlib>
#include <optional>
#include <random>
#include <sstream>

#include "tt/cli/args.hpp"
#include "tt/convert/dynamics_model.hpp"
#include "tt/convert/pose_estimate.hpp"
#include "tt/convert/vector.hpp"
#include "tt/core/mechanism_file.hpp"
#include "tt/core/rest.hpp"
#include "tt/dds/node.hpp"
#include "tt/dynamics/simulator.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"
#include "tt/rig_safety/command_follower.hpp"
#include "tt/rig_safety/rig_safety.hpp"

namespace tt::twin_app {
namespace {

constexpr const char* kUsage = R"(usage: tt-twin [options]          (the DDS twin; tt-twin --offline for scenarios)

The dynamic twin as a rig: reads tt/ik/command and tt/rig/control, writes tt/rig/description, tt/rig/state
(what the rig's sensors would report), tt/twin/truth and tt/health. Starts DISABLED, like hardware.

  --actuator rigid|servo|hydraulic   actuator model (default servo)
  --mechanism FILE         rig file (default $TT_MECHANISM_FILE, else the paper's rig)
  --start X,Y,Z            starts at rest in equilibrium with its centroid there (default 0,0,0.5)
  --gravity                gravity along -z
  --payload KG             point mass fixed at the centroid (default 0)
  --servo-stiffness N/M    servo k_a (default 1e5);  --servo-damping NS/M  servo c_a (default 600)
  --no-load-speed M/S      hydraulic valve sizing: unloaded speed at full opening (default 3.0)
  --supply-pressure PA     hydraulic supply pressure (default 50e5)
  --position-gain 1/M      hydraulic position loop K_p (default 40)
  --feedforward-gain S/M   hydraulic rate feed-forward K_ff (default 1 / no-load speed)
  --command-timeout S      commands stopping for longer while the last one moved: hold and fault (default 0.2)
  --max-lockstep-jump S    sim time: a command stamped further ahead of the twin is refused (default 10)
  --rate HZ                wall time: integration and publication rate (default 500)
  --heartbeat S            sim time: RigState repeated at this wall period while no command comes (default 0.05)
  --sensor-noise-length M  standard deviation of the measured lengths (default 0)
  --sensor-noise-force N   standard deviation of the measured forces (default 0)
  --seed N                 seed of the sensor noise (default 1)
  --topic-prefix P         publish and subscribe under P/ (shadow mode)
  --enabled                start ENABLED instead of DISABLED
  --time-base wall|sim     default $TT_TIME_BASE, else wall
)";

struct TwinOptions {
  dynamics::Model model{};
  Vec3 start{0.0, 0.0, 0.5};
  double command_timeout{0.2};
  double max_lockstep_jump{10.0};
  double rate{500.0};
  double heartbeat{0.05};
  double noise_length{0.0};
  double noise_force{0.0};
  std::uint64_t seed{1};
  std::string prefix;
  bool enabled{false};
  dds::TimeBase time_base{dds::TimeBase::wall};
};

Vec3 parse_vector(const std::string& name, const std::string& text) {
  std::stringstream ss(text);
  Vec3 v;
  char comma = 0;
  if (!(ss >> v.x() >> comma >> v.y() >> comma >> v.z()) || !v.allFinite() || !ss.eof())
    throw std::invalid_argument(name + ": expected X,Y,Z, got '" + text + "'");
  return v;
}

TwinOptions parse_options(cli::Args& args) {
  TwinOptions o;
  const char* env_mechanism = std::getenv("TT_MECHANISM_FILE");
  const std::string mechanism = args.string("--mechanism", env_mechanism ? env_mechanism : "");
  o.model.mechanism = mechanism.empty() ? paper_mechanism() : load_mechanism(mechanism);
  o.model.actuator.kind = actuator_kind_from_string(args.string("--actuator", "servo"));
  o.model.gravity = args.flag("--gravity");
  o.model.payload_mass = args.number("--payload", 0.0);
  o.model.actuator.servo.k_a = args.positive("--servo-stiffness", o.model.actuator.servo.k_a);
  o.model.actuator.servo.c_a = args.number("--servo-damping", o.model.actuator.servo.c_a);
  HydraulicParams& h = o.model.actuator.hydraulic;
  h.no_load_speed = args.positive("--no-load-speed", h.no_load_speed);
  h.supply_pressure = args.positive("--supply-pressure", h.supply_pressure);
  h.position_gain = args.positive("--position-gain", h.position_gain);
  // A rate feed-forward sized for another valve would make the loop lead or lag: it follows the valve.
  h.feedforward_gain = args.number("--feedforward-gain", 1.0 / h.no_load_speed);
  if (auto s = args.value("--start")) o.start = parse_vector("--start", *s);
  o.command_timeout = args.positive("--command-timeout", o.command_timeout);
  o.max_lockstep_jump = args.positive("--max-lockstep-jump", o.max_lockstep_jump);
  o.rate = args.positive("--rate", o.rate);
  o.heartbeat = args.positive("--heartbeat", o.heartbeat);
  o.noise_length = args.number("--sensor-noise-length", 0.0);
  o.noise_force = args.number("--sensor-noise-force", 0.0);
  const double seed = args.number("--seed", 1.0);
  if (seed < 0 || seed != std::floor(seed) || seed > 9e15) throw std::invalid_argument("--seed: expected a non-negative integer");
  o.seed = static_cast<std::uint64_t>(seed);
  o.prefix = args.string("--topic-prefix", "");
  o.enabled = args.flag("--enabled");
  const char* env_base = std::getenv("TT_TIME_BASE");
  o.time_base = dds::parse_time_base(args.string("--time-base", env_base ? env_base : "wall"));
  args.finish();
  if (o.noise_length < 0 || o.noise_force < 0) throw std::invalid_argument("sensor noise must be >= 0");
  dynamics::validate(o.model);
  return o;
}

tt::RigMode to_msg(rig::RigMode mode) {
  switch (mode) {
    case rig::RigMode::disabled: return tt::RIG_MODE_DISABLED;
    case rig::RigMode::enabled: return tt::RIG_MODE_ENABLED;
    case rig::RigMode::fault: return tt::RIG_MODE_FAULT;
    case rig::RigMode::estop: return tt::RIG_MODE_ESTOP;
  }
  return tt::RIG_MODE_FAULT;
}

class TwinNode {
 public:
  TwinNode(dds::Node& node, TwinOptions options)
      : node_(node),
        options_(std::move(options)),
        description_(node.participant(), topics::with_prefix(options_.prefix, topics::kRigDescription),
                     std::string(topics::kRigDescription)),
        states_(node.participant(), topics::with_prefix(options_.prefix, topics::kRigState), std::string(topics::kRigState)),
        truth_(node.participant(), topics::with_prefix(options_.prefix, topics::kTwinTruth), std::string(topics::kTwinTruth)),
        commands_(node.participant(), topics::with_prefix(options_.prefix, topics::kActuatorCommand),
                  std::string(topics::kActuatorCommand)),
        control_(node.participant(), topics::with_prefix(options_.prefix, topics::kRigControl),
                 std::string(topics::kRigControl)),
        simulator_(make_simulator()),
        noise_(options_.seed) {
    if (options_.enabled) lifecycle_.request(rig::Request::enable);
    tt::RigDescription d = convert::describe_rig(options_.model, convert::Backend::twin, TT_VERSION, options_.command_timeout);
    d.header().stamp_ns(now_ns());
    description_.write(d);

    node_.loop().on_data(control_, [this] { on_control(); });
    node_.loop().on_data(commands_, [this] { on_commands(); });
    if (node_.clock().base() == dds::TimeBase::wall) {
      node_.loop().every(std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / options_.rate)), [this] { on_wall_tick(); });
    } else {
      node_.loop().every(std::chrono::nanoseconds(static_cast<std::int64_t>(options_.heartbeat * 1e9)), [this] { on_heartbeat(); });
    }
    node_.loop().every(std::chrono::milliseconds(10), [this] { on_watchdog(); });
    publish_state();
    node_.log().info("{} twin at r = [{}, {}, {}] in {} time, {}; command timeout {} s", tt::to_string(options_.model.actuator.kind),
                     options_.start.x(), options_.start.y(), options_.start.z(), dds::to_string(node_.clock().base()),
                     lifecycle_.enabled() ? "enabled" : "disabled (ttctl rig enable)", options_.command_timeout);
  }

 private:
  dynamics::Simulator make_simulator() {
    Vec3 force;
    const dynamics::State initial = dynamics::equilibrium_state(options_.model, options_.start, &force);
    // The first hold: for the servo model the command whose spring carries the equilibrium force.
    const Vec3 hold = dynamics::holding_command(options_.model, initial, force);
    return dynamics::Simulator(options_.model, initial, dynamics::CommandSchedule::constant(hold));
  }

  [[nodiscard]] bool sim_time() const { return node_.clock().base() == dds::TimeBase::sim; }

  // The stamp of the twin's current state: its integration time in sim time; in wall time the wall instant
  // that integration time stands for (the integrator runs on the steady clock from start-up).
  [[nodiscard]] std::int64_t now_ns() const {
    const auto t_ns = static_cast<std::int64_t>(std::llround(simulator_.state().t * 1e9));
    return sim_time() ? t_ns : dds::wall_ns_of_steady(steady_start_ns_ + t_ns);
  }

  [[nodiscard]] const ActuatorLimits& limits() const { return options_.model.mechanism.actuator; }

  // Holding: the last safe command stopped where it stands now, rate zero. (Its lengths at its own stamp would
  // step the actuators back by rate x the time since that stamp: up to speed_max x command_timeout on a
  // timeout.)
  void hold() {
    simulator_.set_command(rig::make_safe(limits(), simulator_.command().length, Vec3::Zero()).length, Vec3::Zero());
    last_rate_.setZero();
  }

  void fault(std::uint32_t bits, const std::string& reason) {
    const bool was = lifecycle_.mode() == rig::RigMode::fault;
    const bool was_enabled = lifecycle_.enabled();
    lifecycle_.raise(bits, reason);
    hold();
    if (!was) {
      node_.log().error("fault: {}; holding", reason);
      node_.report_error(reason);
    }
    if (was_enabled) settle_held_plant();
  }

  // Sim time: only commands drive the twin's clock, and none come once the rig has left ENABLED. A plant the
  // hold caught mid-motion would stand still mid-swing until the next command: the goal after a reset would
  // start from a platform moving as fast as when the fault came, its actuators stopping dead then (cable
  // slack, or a tracking abort from the sway; seen after a cut link). A physical rig settles while the
  // operator reacts, over tens of seconds on these lightly damped springs; the sim-time twin integrates that settling
  // at once, so its clock jumps ahead by it. Rest here is well inside the planner's (tt/core/rest.hpp), so a
  // goal after the reset is accepted at once. (In wall time the plant settles as the clock runs.)
  void settle_held_plant() {
    if (!sim_time() || settling_) return;
    settling_ = true;
    publish_state();  // the fault or the request's answer first: peers see it before the settling is computed
    constexpr double kSettleMax = 60.0;  // [s] of rig time; the slowest settling seen took 37 s
    constexpr RestThresholds kRest{1e-3, 1e-2};
    const double t0 = simulator_.state().t;
    for (double t = t0; t < t0 + kSettleMax;) {
      const dynamics::Sample now = simulator_.sample();
      if (!why_moving(now.v_world, now.omega_body, kRest)) break;
      advance_to(std::min(t + 0.1, t0 + kSettleMax));
      if (!(simulator_.state().t > t)) break;  // the integration failed (a fault says so): no settling
      t = simulator_.state().t;
    }
    settling_ = false;
    const dynamics::Sample s = simulator_.sample();
    node_.log().info("held plant settled over {:.2f} s of rig time ({:.2g} m/s, {:.2g} rad/s left)", s.t - t0,
                     s.v_world.norm(), s.omega_body.norm());
    publish_state();
  }

  void on_control() {
    control_.take_all([this](const tt::RigControl& c, const auto&) {
      rig::Request r = rig::Request::disable;
      switch (c.request()) {
        case tt::RIG_REQUEST_ENABLE: r = rig::Request::enable; break;
        case tt::RIG_REQUEST_DISABLE: r = rig::Request::disable; break;
        case tt::RIG_REQUEST_ESTOP: r = rig::Request::estop; break;
        case tt::RIG_REQUEST_RESET: r = rig::Request::reset; break;
      }
      const bool was_enabled = lifecycle_.enabled();
      const std::string refused = lifecycle_.request(r);
      // A new activation follows a new stream: nothing of the one before it is extrapolated or blended.
      if (lifecycle_.enabled() && !was_enabled) follower_.reset();
      if (!refused.empty()) node_.log().warn("{} (from {}: {})", refused, c.header().writer_id(), c.reason());
      else node_.log().info("rig control {} from {} ({}): now {}", static_cast<int>(c.request()), c.header().writer_id(),
                            c.reason(), static_cast<int>(to_msg(lifecycle_.mode())));
      if (!lifecycle_.enabled()) hold();
      if (was_enabled && !lifecycle_.enabled()) settle_held_plant();
      if (r == rig::Request::reset || r == rig::Request::enable) node_.set_mode(tt::PROCESS_MODE_RUNNING);
      publish_state();
    });
  }

  void on_commands() {
    commands_.take_all([this](const tt::ActuatorCommand& c, const auto&) {
      last_command_steady_ns_ = dds::steady_now_ns();
      const std::int64_t stamp = c.header().stamp_ns();
      const bool sim = sim_time();
      // Sim time: the command's stamp is the rig's next instant; integrate up to it with what was held. A stamp
      // far ahead (a wall-time stamp, a corrupt one) would tie the process up integrating: refused.
      const double ahead = static_cast<double>(stamp - now_ns()) * 1e-9;
      if (sim && ahead > options_.max_lockstep_jump) {
        if (++jump_refusals_ % 100 == 1)
          node_.log().error("command {} stamped {} s ahead of the twin (limit {} s, --max-lockstep-jump): refused ({} so far)",
                            c.header().seq(), ahead, options_.max_lockstep_jump, jump_refusals_);
        publish_state();
        return;
      }
      if (sim && ahead > 0) advance_to(static_cast<double>(stamp) * 1e-9);
      if (lifecycle_.enabled()) {
        if (sim) apply(c, stamp);
        else follow(c);
      }
      else if (++refused_count_ % 500 == 1)
        node_.log().warn("command {} refused: the rig is not enabled ({} refused so far)", c.header().seq(), refused_count_);
      if (sim) publish_state();
    });
  }

  // Sim time: the command is the rig's input from its stamp on (the lockstep replays exactly what an offline
  // run of the same commands computes).
  void apply(const tt::ActuatorCommand& c, std::int64_t stamp_ns) {
    const rig::SafeCommand safe = rig::make_safe(options_.model.mechanism.actuator, convert::to_eigen(c.length_commanded()),
                                                 convert::to_eigen(c.length_rate_commanded()));
    if (!safe.finite) {
      fault(rig::fault::internal, "non-finite command (seq " + std::to_string(c.header().seq()) + ")");
      return;
    }
    // First-order hold from the command's stamp, l_cmd(t) = length + rate (t - stamp), evaluated at the twin's
    // present (in wall time the command arrives a little after its stamp; in sim time a command stamped
    // before the present is applied without advancing), and kept within the stroke.
    const double since_stamp = static_cast<double>(now_ns() - stamp_ns) * 1e-9;
    const rig::SafeCommand now = rig::make_safe(limits(), safe.length + safe.rate * since_stamp, safe.rate);
    clamped_ = safe.clamped;
    if (safe.clamped && ++clamp_count_ % 100 == 1)
      node_.log().warn("command {} outside the stroke or speed limits: clamped ({} so far)", c.header().seq(), clamp_count_);
    simulator_.set_command(now.length, now.rate);
    last_rate_ = now.rate;
    last_command_seq_ = c.header().seq();
  }

  // Wall time: the command joins the stream the follower interprets as the rig's bridge does (the two swap by
  // configuration); each wall tick steers the simulator along the follower's target (steer_to).
  void follow(const tt::ActuatorCommand& c) {
    const Vec3 length = convert::to_eigen(c.length_commanded());
    const Vec3 rate = convert::to_eigen(c.length_rate_commanded());
    const rig::SafeCommand safe = rig::make_safe(limits(), length, rate);
    if (!safe.finite) {
      fault(rig::fault::internal, "non-finite command (seq " + std::to_string(c.header().seq()) + ")");
      return;
    }
    clamped_ = safe.clamped;
    if (safe.clamped && ++clamp_count_ % 100 == 1)
      node_.log().warn("command {} outside the stroke or speed limits: clamped ({} so far)", c.header().seq(), clamp_count_);
    // The stamp is on this host's wall clock (or one synchronised with it): how late the command came, taken as
    // tt-bridge takes it.
    const std::int64_t late_ns = node_.clock().now_ns() - c.header().stamp_ns();
    follower_.on_command(length, rate, c.header().stamp_ns(), dds::steady_now_ns(), late_ns);
    last_rate_ = safe.rate;
    last_command_seq_ = c.header().seq();
  }

  // Wall time, ENABLED: the simulator's command from its present to t is the chord to the follower's target at
  // t (within the stroke and the speed limit). The command stays continuous, and at every tick it is where the
  // bridge would have put the controller's target; a tick of 1-2 ms re-samples the parabola to microns.
  void steer_to(double t) {
    const auto t_ns = steady_start_ns_ + static_cast<std::int64_t>(std::llround(t * 1e9));
    const std::optional<rig::FollowerTarget> target = follower_.target(t_ns);
    if (!target) return;  // no command since the enable: the hold stays
    const rig::SafeCommand end = rig::make_safe(limits(), target->length, target->rate);
    if (!end.finite) {
      fault(rig::fault::internal, "non-finite command target");
      return;
    }
    const double span = t - simulator_.state().t;
    if (span < 1e-6) {
      simulator_.set_command(end.length, end.rate);
      return;
    }
    const Vec3 from = simulator_.command().length;
    const rig::SafeCommand chord = rig::make_safe(limits(), from, (end.length - from) / span);
    simulator_.set_command(chord.length, chord.rate);
  }

  // Integrates to t with the command held so far. The ramp of a moving command would leave the stroke if
  // commands stopped: each actuator's ramp ends at its stroke end (integrate to the crossing, hold that
  // actuator there, go on).
  dynamics::AdvanceResult advance_within_stroke(double t) {
    dynamics::AdvanceResult total;
    for (;;) {
      const dynamics::CommandSample c = simulator_.command();
      const double t0 = simulator_.state().t;
      double t_end = t;
      for (int i = 0; i < 3; ++i) {
        if (c.rate[i] == 0.0) continue;
        const double end = c.rate[i] > 0 ? limits().length_max : limits().length_min;
        t_end = std::min(t_end, t0 + std::max(0.0, (end - c.length[i]) / c.rate[i]));
      }
      dynamics::AdvanceResult r = simulator_.advance_to(t_end);
      total.slack_events.insert(total.slack_events.end(), r.slack_events.begin(), r.slack_events.end());
      if (!r.ok() || t_end >= t) {
        total.status = r.status;
        total.message = r.message;
        return total;
      }
      Vec3 length = simulator_.command().length, rate = c.rate;
      for (int i = 0; i < 3; ++i) {
        const double end = rate[i] > 0 ? limits().length_max : limits().length_min;
        if (rate[i] != 0.0 && (end - length[i]) / rate[i] <= 1e-12) {
          length[i] = end;
          rate[i] = 0.0;
        }
      }
      simulator_.set_command(length, rate);
    }
  }

  void advance_to(double t) {
    const dynamics::AdvanceResult r = advance_within_stroke(t);
    if (sim_time()) node_.clock().set_sim_ns(now_ns());
    if (!r.ok()) {
      fault(rig::fault::internal, "integration failed: " + r.message);
      simulator_.reset(simulator_.state());
      return;
    }
    for (const dynamics::SlackEvent& e : r.slack_events)
      if (e.slack) fault(rig::fault::cable_slack, "cable " + std::to_string(e.cable) + " slack at t = " + std::to_string(e.t) + " s");
    const Vec3 l = simulator_.sample().length;
    constexpr double kStrokeTolerance = 1e-3;  // servo overshoot allowance before the stroke end stop is a fault
    for (int i = 0; i < 3; ++i)
      if (l[i] < limits().length_min - kStrokeTolerance || l[i] > limits().length_max + kStrokeTolerance)
        fault(rig::fault::stroke_limit, "actuator " + std::to_string(i) + " at " + std::to_string(l[i]) + " m, outside the stroke");
  }

  void on_wall_tick() {
    const double t = static_cast<double>(dds::steady_now_ns() - steady_start_ns_) * 1e-9;
    if (lifecycle_.enabled()) steer_to(t);
    advance_to(t);
    const double behind = static_cast<double>(dds::steady_now_ns() - steady_start_ns_) * 1e-9 - t;
    if (behind > 1.0 / options_.rate) {
      if (++overruns_ % 100 == 1)
        node_.log().warn("integration slower than real time ({} overruns, {} ticks skipped)", overruns_, node_.loop().overruns());
      // A second of ticks in a row behind real time is no longer a hiccup: peers see it in Health.
      if (++overruns_in_a_row_ == static_cast<std::uint64_t>(options_.rate))
        node_.report_error("integration slower than real time for 1 s (" + std::to_string(overruns_) + " overruns)");
    } else {
      overruns_in_a_row_ = 0;
    }
    publish_state();
  }

  void on_heartbeat() {
    if (dds::steady_now_ns() - last_command_steady_ns_ > static_cast<std::int64_t>(options_.heartbeat * 1e9)) publish_state();
  }

  void on_watchdog() {
    if (!lifecycle_.enabled() || last_command_steady_ns_ == 0) return;
    const double since = static_cast<double>(dds::steady_now_ns() - last_command_steady_ns_) * 1e-9;
    if (rig::command_timed_out(last_rate_.cwiseAbs().maxCoeff() > rig::kMovingRate, since, options_.command_timeout)) {
      char reason[128];
      std::snprintf(reason, sizeof reason, "no command for %.3f s while moving (timeout %.3f s)", since, options_.command_timeout);
      fault(rig::fault::command_timeout, reason);
      publish_state();
    } else if (sim_time() && since > options_.command_timeout && !last_rate_.isZero()) {
      // A stream that ended at rest: its residual rate (the settling sway) is not ramped on for ever. (In wall
      // time the follower's target holds at the timeout.)
      hold();
    }
  }

  void publish_state() {
    const dynamics::Sample s = simulator_.sample();
    const std::int64_t stamp = now_ns();
    // (A normal distribution needs a positive standard deviation: made only when there is noise.)
    Vec3 length = s.length, force = s.force;
    if (options_.noise_length > 0) {
      std::normal_distribution<double> noise_l(0.0, options_.noise_length);
      for (int i = 0; i < 3; ++i) length[i] += noise_l(noise_);
    }
    if (options_.model.actuator.kind == ActuatorKind::hydraulic) {
      // What a pressure-based load cell reports: the chamber forces, without the friction it cannot see.
      const HydraulicParams& h = options_.model.actuator.hydraulic;
      force = s.pressure_a * h.area_a() - s.pressure_b * h.area_b();
    }
    if (options_.noise_force > 0) {
      std::normal_distribution<double> noise_f(0.0, options_.noise_force);
      for (int i = 0; i < 3; ++i) force[i] += noise_f(noise_);
    }

    tt::RigState st;
    st.header().stamp_ns(stamp);
    st.length_measured(convert::to_array(length));
    st.length_rate_measured(convert::to_array(s.length_rate));
    st.force_measured(convert::to_array(force));
    st.pressure_a(convert::to_array(s.pressure_a));
    st.pressure_b(convert::to_array(s.pressure_b));
    // The pose the rig's own sensors imply, as tt-bridge estimates it (tt::estimation; its quasi-static fallback
    // is flagged in pose_estimate_kind).
    convert::write_pose_estimate(estimation::update(estimator_model_, estimator_, {s.t, length, s.length_rate, force}), st);
    st.mode(to_msg(lifecycle_.mode()));
    st.fault_flags(lifecycle_.faults());
    st.fault_text(lifecycle_.fault_text());
    st.last_command_seq(last_command_seq_);
    st.clamped(clamped_);
    states_.write(st);

    tt::TwinTruth truth = convert::twin_truth_from(options_.model, s, stamp);
    truth_.write(truth);
  }

  dds::Node& node_;
  TwinOptions options_;
  dds::Writer<tt::RigDescriptionPubSubType> description_;
  dds::Writer<tt::RigStatePubSubType> states_;
  dds::Writer<tt::TwinTruthPubSubType> truth_;
  dds::Reader<tt::ActuatorCommandPubSubType> commands_;
  dds::Reader<tt::RigControlPubSubType> control_;
  dynamics::Simulator simulator_;
  rig::RigLifecycle lifecycle_;
  rig::CommandFollower follower_{options_.command_timeout};  ///< wall time: the target the commands define
  std::mt19937_64 noise_;
  estimation::EstimatorModel estimator_model_{
      convert::estimator_model_from(options_.model, options_.noise_length, options_.noise_force)};
  estimation::EstimatorState estimator_{};
  Vec3 last_rate_{Vec3::Zero()};
  std::uint64_t last_command_seq_{0};
  std::int64_t last_command_steady_ns_{0};
  // Wall time: integration time 0 is this instant.
  std::int64_t steady_start_ns_{dds::steady_now_ns()};
  bool clamped_{false};
  bool settling_{false};
  std::uint64_t clamp_count_{0};
  std::uint64_t overruns_{0};
  std::uint64_t overruns_in_a_row_{0};
  std::uint64_t jump_refusals_{0};
  std::uint64_t refused_count_{0};
};

}  // namespace

int run_twin_node(int argc, char** argv) {
  return dds::run_main("tt-twin", argc, argv, [](dds::MainContext& ctx) {
    cli::Args args(ctx.args);
    if (args.help() || args.flag("--help-dds")) {
      std::printf("%s%s", kUsage, std::string(dds::dds_options_help()).c_str());
      return 0;
    }
    TwinOptions options = parse_options(args);
    dds::Node node{{.name = "tt-twin", .dds = ctx.dds, .time_base = options.time_base}};
    TwinNode twin(node, std::move(options));
    node.run();
    return 0;
  });
}

}  // namespace tt::twin_app
