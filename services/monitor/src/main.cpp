// tt-monitor: the rig against its shadow twin's prediction, alarms on divergence (DESIGN.md §9, README.md).

#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <optional>

#include "tt/cli/args.hpp"
#include "tt/convert/vector.hpp"
#include "tt/dds/node.hpp"
#include "tt/monitor/detector.hpp"
#include "tt/monitor/thresholds.hpp"
#include "tt/msgs/AlarmPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

constexpr const char* kUsage = R"(usage: tt-monitor (--thresholds FILE | --learn FILE) [options]

Pairs each measurement on tt/rig/state with the shadow twin's prediction for the same stamp on
P/tt/rig/state (tt-twin --shadow --topic-prefix P) and compares lengths, forces and the estimated centroid.
Alarms go to tt/monitor/alarm (raised and cleared), and to the log.

  --shadow-prefix P   the shadow twin's topic prefix (default shadow)
  --thresholds FILE   the bounds a healthy rig stays within, as --learn writes them
  --learn FILE        learning run on a healthy rig: no alarms; on exit (SIGINT/SIGTERM or --duration) the
                      thresholds are written to FILE: margin x the worst residual of each channel
  --margin M          learning: the factor over the worst healthy residual (default 3, >= 1)
  --length-resolution M  learning: the length transducers' count; no length bound is set under margin x 2
                      counts (default 1e-6, the register map's)
  --persistence N     learning: consecutive samples over a threshold that raise an alarm (default 3)
  --mean-window N     learning: the means are over N samples (default 125: 0.25 s of a 500 Hz rig; 0: none)
  --action alarm|disable|estop  what a raised divergence alarm does besides the alarm: nothing (default),
                      or a RigControl DISABLE or ESTOP request to the rig (tt/rig/control)
  --lost-after S      no prediction for S seconds of measurements: a prediction_lost alarm (default 0.5)
  --duration S        stop after S seconds (default: run until SIGINT/SIGTERM)
  --check-centroid    also compare the rig's estimated centroid with the shadow's (off by default: on the
                      hardware path the estimate's own error, 1 to 3 mm in motion and history-dependent at rest,
                      varies from run to run more than any bound learned on one run)
  --residuals FILE    also write every residual as CSV (stamp_ns, length 0..2 [m], force 0..2 [N], centroid [m],
                      at_rest 0/1)
  --time-base wall|sim  default $TT_TIME_BASE, else wall
)";

enum class Action { alarm, disable, estop };

Action parse_action(const std::string& s) {
  if (s == "alarm") return Action::alarm;
  if (s == "disable") return Action::disable;
  if (s == "estop") return Action::estop;
  throw std::invalid_argument("--action: expected alarm, disable or estop, got '" + s + "'");
}

struct Options {
  std::string prefix{"shadow"};
  std::optional<std::string> thresholds_file;
  std::optional<std::string> learn_file;
  double margin{3.0};
  double length_resolution{1e-6};
  int persistence{3};
  int mean_window{125};
  Action action{Action::alarm};
  double lost_after{0.5};
  double duration{0.0};
  std::optional<std::string> residuals_file;
  bool check_centroid{false};
  tt::dds::TimeBase time_base{tt::dds::TimeBase::wall};
};

tt::AlarmKind to_msg(tt::monitor::AlarmKind k) {
  switch (k) {
    case tt::monitor::AlarmKind::length_divergence: return tt::ALARM_KIND_LENGTH_DIVERGENCE;
    case tt::monitor::AlarmKind::force_divergence: return tt::ALARM_KIND_FORCE_DIVERGENCE;
    case tt::monitor::AlarmKind::pose_divergence: return tt::ALARM_KIND_POSE_DIVERGENCE;
    case tt::monitor::AlarmKind::prediction_lost: return tt::ALARM_KIND_PREDICTION_LOST;
  }
  return tt::ALARM_KIND_PREDICTION_LOST;
}

// DDS in (the rig's state and the shadow's prediction), one call to the detector per pair, DDS out.
class MonitorNode {
 public:
  MonitorNode(tt::dds::Node& node, Options o)
      : node_(node),
        options_(std::move(o)),
        measured_(node.participant(), std::string(tt::topics::kRigState), std::string(tt::topics::kRigState)),
        predicted_(node.participant(), tt::topics::with_prefix(options_.prefix, tt::topics::kRigState),
                   std::string(tt::topics::kRigState)),
        alarms_(node.participant(), std::string(tt::topics::kAlarm), std::string(tt::topics::kAlarm)),
        control_(node.participant(), std::string(tt::topics::kRigControl), std::string(tt::topics::kRigControl)) {
    if (options_.thresholds_file) detector_.emplace(tt::monitor::load_thresholds(*options_.thresholds_file));
    mean_ = tt::monitor::MeanFilter(detector_ ? detector_->thresholds().mean_window : options_.mean_window);
    healthy_.mean_window = options_.mean_window;
    if (options_.residuals_file) {
      residuals_.reset(std::fopen(options_.residuals_file->c_str(), "w"));
      if (!residuals_) throw std::runtime_error("--residuals " + *options_.residuals_file + ": cannot be written");
      std::fprintf(residuals_.get(), "stamp_ns,length_0,length_1,length_2,force_0,force_1,force_2,centroid,at_rest\n");
    }
    node_.loop().on_data(measured_, [this] { on_measured(); });
    node_.loop().on_data(predicted_, [this] { on_predicted(); });
    node_.loop().every(std::chrono::milliseconds(100), [this] { check_lost(); });
    if (options_.duration > 0)
      node_.loop().every(std::chrono::nanoseconds(static_cast<std::int64_t>(options_.duration * 1e9)), [this] { node_.stop(); });
    if (detector_) {
      const tt::monitor::Thresholds& t = detector_->thresholds();
      node_.log().info("monitoring tt/rig/state against {}: thresholds moving / at rest: length [{:.3g}, {:.3g}, {:.3g}] / "
                       "[{:.3g}, {:.3g}, {:.3g}] m, force [{:.3g}, {:.3g}, {:.3g}] / [{:.3g}, {:.3g}, {:.3g}] N, centroid {:.3g} / "
                       "{:.3g} m, {} samples in a row; action {}",
                       tt::topics::with_prefix(options_.prefix, tt::topics::kRigState), t.moving.length[0], t.moving.length[1],
                       t.moving.length[2], t.rest.length[0], t.rest.length[1], t.rest.length[2], t.moving.force[0],
                       t.moving.force[1], t.moving.force[2], t.rest.force[0], t.rest.force[1], t.rest.force[2],
                       t.moving.position, t.rest.position, t.persistence,
                       options_.action == Action::alarm ? "alarm only" : options_.action == Action::disable ? "disable" : "e-stop");
    } else {
      node_.log().info("learning the healthy residuals of tt/rig/state against {} (thresholds to {} on exit)",
                       tt::topics::with_prefix(options_.prefix, tt::topics::kRigState), *options_.learn_file);
    }
  }

  // Learning: the thresholds file. Returns the exit status.
  int finish() {
    node_.log().info("{} pairs compared, {} measurements without a prediction", pairs_, unpaired_);
    if (!options_.learn_file) return 0;
    try {
      const tt::monitor::Thresholds t =
          tt::monitor::learn_thresholds(healthy_, options_.margin, options_.persistence, options_.length_resolution);
      tt::monitor::save_thresholds(*options_.learn_file, t, "learned by tt-monitor --learn on a healthy run");
      for (const auto& [what, h] : {std::pair{"moving", &healthy_.moving}, std::pair{"at rest", &healthy_.rest},
                                    std::pair{"moving, means", &healthy_.moving_mean}, std::pair{"at rest, means", &healthy_.rest_mean}})
        std::printf("learned %s over %llu samples: worst length [%.3g, %.3g, %.3g] m, force [%.3g, %.3g, %.3g] N, centroid %.3g m\n",
                    what, static_cast<unsigned long long>(h->samples), h->worst_length[0], h->worst_length[1],
                    h->worst_length[2], h->worst_force[0], h->worst_force[1], h->worst_force[2], h->worst_position);
      std::printf("thresholds (margin %.3g) -> %s\n", options_.margin, options_.learn_file->c_str());
      return 0;
    } catch (const std::exception& e) {
      node_.log().error("no thresholds written: {}", e.what());
      return 1;
    }
  }

 private:
  struct Pending {
    std::int64_t stamp_ns;
    tt::RigState state;
  };

  void on_measured() {
    measured_.take_all([this](const tt::RigState& s, const auto&) {
      if (first_measured_ns_ == 0) first_measured_ns_ = s.header().stamp_ns();
      last_measured_ns_ = s.header().stamp_ns();
      if (!match(predictions_, s, false)) keep(measurements_, s);
    });
  }
  void on_predicted() {
    predicted_.take_all([this](const tt::RigState& p, const auto&) {
      last_paired_ns_ = std::max(last_paired_ns_, p.header().stamp_ns());
      if (!match(measurements_, p, true)) keep(predictions_, p);
    });
  }

  // Keeps a sample until its pair comes; what is older than 2 s of stamps has lost its pair.
  void keep(std::deque<Pending>& q, const tt::RigState& s) {
    q.push_back({s.header().stamp_ns(), s});
    while (!q.empty() && q.front().stamp_ns < s.header().stamp_ns() - 2'000'000'000) {
      if (&q == &measurements_) ++unpaired_;
      q.pop_front();
    }
  }

  bool match(std::deque<Pending>& q, const tt::RigState& s, bool s_is_prediction) {
    for (auto it = q.begin(); it != q.end(); ++it) {
      if (it->stamp_ns != s.header().stamp_ns()) continue;
      const tt::RigState& m = s_is_prediction ? it->state : s;
      const tt::RigState& p = s_is_prediction ? s : it->state;
      compare(m, p);
      // Samples before the pair never get one: the writers keep stamp order.
      if (&q == &measurements_) unpaired_ += static_cast<std::uint64_t>(it - q.begin());
      q.erase(q.begin(), it + 1);
      return true;
    }
    return false;
  }

  void compare(const tt::RigState& m, const tt::RigState& p) {
    ++pairs_;
    using tt::convert::to_eigen;
    tt::monitor::Residual r;
    r.stamp_ns = m.header().stamp_ns();
    r.length = to_eigen(m.length_measured()) - to_eigen(p.length_measured());
    r.force = to_eigen(m.force_measured()) - to_eigen(p.force_measured());
    // At rest as commanded (the prediction's rates), not as measured: a fault that sets the rig moving must be
    // judged by the rest bounds it broke, not by the looser ones of motion.
    r.at_rest = rest_.update(r.stamp_ns, to_eigen(p.length_rate_measured()));
    if (options_.check_centroid && m.pose_valid() && m.pose_estimate_kind() == tt::POSE_ESTIMATE_DYNAMIC && p.pose_valid())
      r.position = (to_eigen(m.position_estimate_base()) - to_eigen(p.position_estimate_base())).norm();
    if (residuals_)
      std::fprintf(residuals_.get(), "%lld,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.9g,%d\n", static_cast<long long>(r.stamp_ns), r.length[0],
                   r.length[1], r.length[2], r.force[0], r.force[1], r.force[2], r.position.value_or(NAN), r.at_rest ? 1 : 0);
    const std::optional<tt::monitor::Residual> mean = mean_.update(r);
    if (!detector_) {
      healthy_.add(r);
      if (mean) healthy_.add_mean(*mean);
      return;
    }
    publish(detector_->update(r));
    if (mean) publish(detector_->update_mean(*mean));
  }

  void check_lost() {
    if (!detector_ || last_measured_ns_ == 0) return;
    // From the first measurement on: a shadow started with the monitor has lost_after to send its first one.
    const bool lost = last_measured_ns_ - std::max(last_paired_ns_, first_measured_ns_) >
                      static_cast<std::int64_t>(options_.lost_after * 1e9);
    publish(detector_->prediction(lost, last_measured_ns_,
                                  last_paired_ns_ == 0 ? "none received yet (is tt-twin --shadow running?)"
                                                       : "none for " + std::to_string(options_.lost_after) + " s of measurements"));
  }

  void publish(const std::vector<tt::monitor::AlarmEvent>& events) {
    for (const tt::monitor::AlarmEvent& e : events) {
      tt::Alarm a;
      a.header().stamp_ns(e.stamp_ns);
      a.kind(to_msg(e.kind));
      a.member(e.member);
      a.state(e.raised ? tt::ALARM_STATE_RAISED : tt::ALARM_STATE_CLEARED);
      a.residual(e.residual);
      a.threshold(e.threshold);
      a.since_ns(e.since_ns);
      std::string text = e.text;
      const bool divergence = e.kind != tt::monitor::AlarmKind::prediction_lost;
      if (e.raised && divergence && options_.action != Action::alarm) {
        tt::RigControl c;
        c.request(options_.action == Action::disable ? tt::RIG_REQUEST_DISABLE : tt::RIG_REQUEST_ESTOP);
        c.reason("tt-monitor: " + e.text);
        control_.write(c);
        text += options_.action == Action::disable ? "; rig disabled" : "; rig e-stopped";
      }
      a.text(text);
      alarms_.write(a);
      if (e.kind == tt::monitor::AlarmKind::prediction_lost && e.raised) node_.report_error(text);
      else if (e.kind == tt::monitor::AlarmKind::prediction_lost) node_.set_mode(tt::PROCESS_MODE_RUNNING, "");
      if (e.raised) node_.log().warn("ALARM {}: {}", tt::monitor::to_string(e.kind), text);
      else node_.log().info("cleared {}: {}", tt::monitor::to_string(e.kind), text);
    }
  }

  tt::dds::Node& node_;
  Options options_;
  tt::dds::Reader<tt::RigStatePubSubType> measured_;
  tt::dds::Reader<tt::RigStatePubSubType> predicted_;
  tt::dds::Writer<tt::AlarmPubSubType> alarms_;
  tt::dds::Writer<tt::RigControlPubSubType> control_;
  std::optional<tt::monitor::Detector> detector_;
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, FileCloser> residuals_;
  tt::monitor::HealthyRun healthy_;
  tt::monitor::RestTracker rest_;
  tt::monitor::MeanFilter mean_{0};
  std::deque<Pending> measurements_;
  std::deque<Pending> predictions_;
  std::int64_t first_measured_ns_{0};
  std::int64_t last_measured_ns_{0};
  std::int64_t last_paired_ns_{0};
  std::uint64_t pairs_{0};
  std::uint64_t unpaired_{0};
};

}  // namespace

int main(int argc, char** argv) {
  return tt::dds::run_main("tt-monitor", argc, argv, [](tt::dds::MainContext& ctx) {
    tt::cli::Args args(ctx.args);
    if (args.help()) {
      std::printf("%s%s", kUsage, std::string(tt::dds::dds_options_help()).c_str());
      return 0;
    }
    Options o;
    o.prefix = args.string("--shadow-prefix", o.prefix);
    o.thresholds_file = args.value("--thresholds");
    o.learn_file = args.value("--learn");
    o.margin = args.number("--margin", o.margin);
    o.length_resolution = args.number("--length-resolution", o.length_resolution);
    const double persistence = args.positive("--persistence", o.persistence);
    const double mean_window = args.number("--mean-window", o.mean_window);
    o.action = parse_action(args.string("--action", "alarm"));
    o.lost_after = args.positive("--lost-after", o.lost_after);
    o.duration = args.number("--duration", 0.0);
    o.residuals_file = args.value("--residuals");
    o.check_centroid = args.flag("--check-centroid");
    o.time_base = tt::dds::time_base_from(args.value("--time-base"));
    args.finish();
    if (o.thresholds_file.has_value() == o.learn_file.has_value())
      throw std::invalid_argument("give exactly one of --thresholds FILE and --learn FILE");
    if (persistence != std::floor(persistence) || persistence > 1000) throw std::invalid_argument("--persistence: expected an integer 1..1000");
    o.persistence = static_cast<int>(persistence);
    if (mean_window < 0 || mean_window != std::floor(mean_window) || mean_window > 100000)
      throw std::invalid_argument("--mean-window: expected an integer 0..100000");
    o.mean_window = static_cast<int>(mean_window);
    if (!(o.margin >= 1)) throw std::invalid_argument("--margin: expected M >= 1");
    if (o.prefix.empty()) throw std::invalid_argument("--shadow-prefix: must not be empty");
    tt::dds::Node node{{.name = "tt-monitor", .dds = ctx.dds, .time_base = o.time_base}};
    MonitorNode monitor(node, std::move(o));
    node.run();
    return monitor.finish();
  });
}
