#include "twin_node.hpp"
#include "shadow_node.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "tt/cli/args.hpp"
#include "tt/convert/dynamics_model.hpp"
#include "tt/convert/pose_estimate.hpp"
#include "tt/convert/rig_mode.hpp"
#include "tt/convert/vector.hpp"
#include "tt/core/mechanism_file.hpp"
#include "tt/core/time.hpp"
#include "tt/dds/node.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"
#include "tt/twin_rig/twin_rig.hpp"

namespace tt::twin_app {
namespace {

constexpr const char* kUsage = R"(usage: tt-twin [options]          (the DDS twin; tt-twin --offline for scenarios)

The dynamic twin as a rig: reads tt/ik/command and tt/rig/control, writes tt/rig/description, tt/rig/state
(what the rig's sensors would report), tt/twin/truth and tt/health. Starts DISABLED, like hardware.

  --actuator rigid|servo|hydraulic   actuator model (default: the rig file's, else servo)
  --mechanism FILE         rig file (default $TT_MECHANISM_FILE, else the paper's rig); its optional "model"
                           section (per-spring stiffness, payload, actuator parameters; tt-calibrate writes
                           it) gives the defaults of the options below
  --start X,Y,Z            starts at rest in equilibrium with its centroid there (default 0,0,0.5)
  --gravity                gravity along -z
  --payload KG             point mass fixed at the centroid (default: the rig file's, else 0)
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
  --topic-prefix P         publish and subscribe under P/ (a second twin beside the first)
  --shadow                 shadow mode (needs --topic-prefix): read the rig's tt/ik/command and tt/rig/state,
                           predict each measurement with this model and publish the prediction as P/tt/rig/state
                           (stamped as the measurement), the plant as P/tt/twin/truth (twin/app/README.md)
  --resync-period S        shadow: also reset to the rig's measured state every S seconds (default 0: only at
                           start and whenever the rig is enabled again)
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
  bool shadow{false};
  double resync_period{0.0};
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
  // The rig file's "model" section (a calibrated rig) gives the defaults; the options below override it.
  if (!mechanism.empty()) dynamics::apply(load_rig_file(mechanism), o.model);
  o.model.actuator.kind = actuator_kind_from_string(args.string("--actuator", to_string(o.model.actuator.kind)));
  o.model.gravity = args.flag("--gravity");
  o.model.payload_mass = args.number("--payload", o.model.payload_mass);
  o.model.actuator.servo.k_a = args.positive("--servo-stiffness", o.model.actuator.servo.k_a);
  o.model.actuator.servo.c_a = args.number("--servo-damping", o.model.actuator.servo.c_a);
  HydraulicParams& h = o.model.actuator.hydraulic;
  const double file_no_load_speed = h.no_load_speed;
  h.no_load_speed = args.positive("--no-load-speed", h.no_load_speed);
  h.supply_pressure = args.positive("--supply-pressure", h.supply_pressure);
  h.position_gain = args.positive("--position-gain", h.position_gain);
  // A rate feed-forward sized for another valve would make the loop lead or lag: it follows the valve.
  // (A rig file that names the gain keeps it unless the valve is resized here.)
  const bool valve_resized = h.no_load_speed != file_no_load_speed;
  h.feedforward_gain = args.number("--feedforward-gain", valve_resized ? 1.0 / h.no_load_speed : h.feedforward_gain);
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
  o.shadow = args.flag("--shadow");
  o.resync_period = args.number("--resync-period", o.resync_period);
  o.enabled = args.flag("--enabled");
  o.time_base = dds::time_base_from(args.value("--time-base"));
  args.finish();
  if (o.noise_length < 0 || o.noise_force < 0) throw std::invalid_argument("sensor noise must be >= 0");
  if (o.shadow && o.prefix.empty()) throw std::invalid_argument("--shadow needs --topic-prefix P");
  if (!(o.resync_period >= 0)) throw std::invalid_argument("--resync-period: expected S >= 0 (0: never)");
  dynamics::validate(o.model);
  return o;
}

twin_rig::Config rig_config(const TwinOptions& o) {
  return {.model = o.model,
          .start = o.start,
          .time_base = o.time_base == dds::TimeBase::sim ? twin_rig::TimeBase::sim : twin_rig::TimeBase::wall,
          .command_timeout = o.command_timeout,
          .max_lockstep_jump = o.max_lockstep_jump,
          .noise_length = o.noise_length,
          .noise_force = o.noise_force,
          .seed = o.seed,
          .enabled = o.enabled};
}

// DDS in, one call to the twin rig (tt::twin_rig), DDS out.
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
        rig_(rig_config(options_), dds::steady_now_ns()) {
    tt::RigDescription d = convert::describe_rig(options_.model, convert::Backend::twin, TT_VERSION, options_.command_timeout);
    d.header().stamp_ns(stamp_ns(rig_.now_ns()));
    description_.write(d);

    node_.loop().on_data(control_, [this] { on_control(); });
    node_.loop().on_data(commands_, [this] { on_commands(); });
    if (sim_time()) {
      node_.loop().every(std::chrono::nanoseconds(static_cast<std::int64_t>(options_.heartbeat * 1e9)), [this] { on_heartbeat(); });
    } else {
      node_.loop().every(std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / options_.rate)), [this] { on_wall_tick(); });
    }
    node_.loop().every(std::chrono::milliseconds(10), [this] { handle(rig_.watchdog(dds::steady_now_ns())); });
    handle(rig_.start());
    node_.log().info("{} twin at r = [{}, {}, {}] in {} time, {}; command timeout {} s", tt::to_string(options_.model.actuator.kind),
                     options_.start.x(), options_.start.y(), options_.start.z(), dds::to_string(node_.clock().base()),
                     rig_.lifecycle().enabled() ? "enabled" : "disabled (ttctl rig enable)", options_.command_timeout);
  }

 private:
  [[nodiscard]] bool sim_time() const { return node_.clock().base() == dds::TimeBase::sim; }

  // The stamp of an instant of the twin rig: sim time, the integration time itself; wall time, the wall
  // instant of that steady one.
  [[nodiscard]] std::int64_t stamp_ns(std::int64_t rig_ns) const {
    return sim_time() ? rig_ns : dds::wall_ns_of_steady(rig_ns);
  }

  void handle(const twin_rig::Outcome& out) {
    if (sim_time()) node_.clock().set_sim_ns(rig_.now_ns());
    for (const twin_rig::Note& n : out.notes) {
      switch (n.level) {
        case twin_rig::Note::Level::info: node_.log().info("{}", n.text); break;
        case twin_rig::Note::Level::warn: node_.log().warn("{}", n.text); break;
        case twin_rig::Note::Level::error: node_.log().error("{}", n.text); break;
      }
    }
    if (out.fault) {
      node_.log().error("fault: {}; holding", *out.fault);
      node_.report_error(*out.fault);
    }
    if (out.publish || out.settle) publish_state();  // the fault or the request's answer first
    if (!out.settle) return;
    const twin_rig::Settling s = rig_.settle_held_plant();
    if (sim_time()) node_.clock().set_sim_ns(rig_.now_ns());
    if (s.fault) {
      node_.log().error("fault while the held plant settled: {}; holding", *s.fault);
      node_.report_error(*s.fault);
    }
    node_.log().info("held plant settled over {:.2f} s of rig time ({:.2g} m/s, {:.2g} rad/s left); estimator {} over {:.3f} s more",
                     s.duration, s.speed, s.angular_speed, s.estimator_converged ? "converged" : "NOT converged",
                     s.estimator_time);
    publish_state();
  }

  void on_control() {
    control_.take_all([this](const tt::RigControl& c, const auto&) {
      rig::Request r = rig::Request::disable;
      try {
        r = convert::request_from(c.request());
      } catch (const std::invalid_argument& e) {
        node_.log().error("{} from {}: taken as disable", e.what(), c.header().writer_id());
      }
      const twin_rig::Outcome out = rig_.on_request(r);
      if (out.refused) node_.log().warn("{} (from {}: {})", *out.refused, c.header().writer_id(), c.reason());
      else node_.log().info("rig control {} from {} ({}): now {}", static_cast<int>(c.request()), c.header().writer_id(),
                            c.reason(), static_cast<int>(convert::to_msg(rig_.lifecycle().mode())));
      if (r == rig::Request::reset || r == rig::Request::enable) node_.set_mode(tt::PROCESS_MODE_RUNNING);
      handle(out);
    });
  }

  void on_commands() {
    commands_.take_all([this](const tt::ActuatorCommand& c, const auto&) {
      // Wall time: the stamp is on this host's wall clock (or one synchronised with it): how late the command
      // came, taken as tt-bridge takes it.
      const std::int64_t late_ns = sim_time() ? 0 : node_.clock().now_ns() - c.header().stamp_ns();
      handle(rig_.on_command({.seq = c.header().seq(),
                              .stamp_ns = c.header().stamp_ns(),
                              .length = convert::to_eigen(c.length_commanded()),
                              .rate = convert::to_eigen(c.length_rate_commanded())},
                             dds::steady_now_ns(), late_ns));
    });
  }

  void on_wall_tick() {
    const std::int64_t tick_ns = dds::steady_now_ns();
    const twin_rig::Outcome out = rig_.tick(tick_ns);
    const double behind = seconds(dds::steady_now_ns() - tick_ns);  // the integration's, before the writes'
    handle(out);
    if (behind > 1.0 / options_.rate) {
      if (++overruns_ % 100 == 1)
        node_.log().warn("integration slower than real time ({} overruns, {} ticks skipped)", overruns_, node_.loop().overruns());
      // A second of ticks in a row behind real time is no longer a hiccup: peers see it in Health.
      if (++overruns_in_a_row_ == static_cast<std::uint64_t>(options_.rate))
        node_.report_error("integration slower than real time for 1 s (" + std::to_string(overruns_) + " overruns)");
    } else {
      overruns_in_a_row_ = 0;
    }
  }

  void on_heartbeat() {
    if (dds::steady_now_ns() - rig_.last_command_steady_ns() > static_cast<std::int64_t>(options_.heartbeat * 1e9))
      publish_state();
  }

  void publish_state() {
    const twin_rig::Report r = rig_.measure();
    const std::int64_t stamp = stamp_ns(rig_.ns_of(r.t));
    tt::RigState st;
    st.header().stamp_ns(stamp);
    st.length_measured(convert::to_array(r.measured.length));
    st.length_rate_measured(convert::to_array(r.measured.length_rate));
    st.force_measured(convert::to_array(r.measured.force));
    st.pressure_a(convert::to_array(r.pressure_a));
    st.pressure_b(convert::to_array(r.pressure_b));
    convert::write_pose_estimate(r.estimate, st);
    st.mode(convert::to_msg(r.mode));
    st.fault_flags(r.faults);
    st.fault_text(r.fault_text);
    st.last_command_seq(r.last_command_seq);
    st.clamped(r.clamped);
    states_.write(st);
    tt::TwinTruth truth = convert::twin_truth_from(options_.model, rig_.truth(), stamp);
    truth_.write(truth);
  }

  dds::Node& node_;
  TwinOptions options_;
  dds::Writer<tt::RigDescriptionPubSubType> description_;
  dds::Writer<tt::RigStatePubSubType> states_;
  dds::Writer<tt::TwinTruthPubSubType> truth_;
  dds::Reader<tt::ActuatorCommandPubSubType> commands_;
  dds::Reader<tt::RigControlPubSubType> control_;
  twin_rig::TwinRig rig_;
  std::uint64_t overruns_{0};
  std::uint64_t overruns_in_a_row_{0};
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
    dds::Node node{{.name = options.shadow ? "tt-twin-shadow" : "tt-twin", .dds = ctx.dds, .time_base = options.time_base}};
    if (options.shadow) {
      run_shadow_node(node, {.model = options.model,
                             .prefix = options.prefix,
                             .resync_period = options.resync_period,
                             .command_timeout = options.command_timeout,
                             .wall_time = options.time_base == dds::TimeBase::wall});
      return 0;
    }
    TwinNode twin(node, std::move(options));
    node.run();
    return 0;
  });
}

}  // namespace tt::twin_app
