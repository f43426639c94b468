// tt-mission: the main job's client. Enables the rig, runs a list of goals through the planner, and scores
// what the rig did from the topics alone: centroid tracking error against the twin's truth, actuator force
// ranges, the least cable tension, loop latency setpoint -> command -> state, and deadline misses.
// Writes summary.json and prints its path last.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "tt/mission/scorecard.hpp"
#include "tt/cli/args.hpp"
#include "tt/dds/node.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/IkStatusPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/goal_refusal.hpp"
#include "tt/msgs/topics.hpp"

namespace {

using namespace std::chrono_literals;
using tt::mission::TrajectoryRecorder;

constexpr const char* kUsage = R"(usage: tt-mission [options]

Runs goals through tt-planner on a live rig and scores them (the README's main job does this).

  --goals LIST            comma-separated: eq31, eq32 (default eq31,eq32)
  --periods N             full-speed periods per goal (default 3); errors are scored after the first
  --period S              period of the paper's trajectories (default 1)
  --out FILE              summary file (default summary.json)
  --compare FILE          a summary of the same goals run with another IK mode: its max errors are reported
                          beside these as max_error_quasistatic_m
  --label TEXT            a name for this run in the summary
  --other-rig FILE        the summary of the same goals run on the other rig path (the twin's for a bridge run,
                          the bridge's for a twin run): the summary gets a `rigs` section with both side by side
  --timeout S             how long to wait for the rig and the planner to answer (default 10)
  --ready-timeout S       how long a goal is sent again while the planner refuses it because the loop is not
                          ready yet (no rig state or description, rig not yet enabled, no IK service ready);
                          past it tt-mission stops with exit 5 (default: --timeout)
  --max-error M           fail (exit 4) when a trajectory's max error exceeds M
  --control-period S      the loop period that counts a late state as a deadline miss (default 0.002)
  --truth-period S        the rig's truth period: a trajectory expects (periods - 1) * period / S scored samples
                          (default: --control-period)
  --sample-margin F       the fraction of those it may miss (truth is best effort; default 0.1)
  --truth-topic T         where the twin's truth is read (default tt/twin/truth)
exit status: 0 every goal succeeded; 1 a goal did not succeed or bad options; 3 no rig or planner answered, or
the rig did not enable; 4 a max error over --max-error; 5 the loop was not ready within --ready-timeout; 6 a
trajectory scored fewer samples than expected (the truth stream was cut or thin)
)";

struct Options {
  std::vector<std::string> goals{"eq31", "eq32"};
  int periods{3};
  double period{1.0};
  std::string out{"summary.json"};
  std::string compare;
  std::string other_rig;
  std::string label;
  double timeout{10.0};
  double ready_timeout{10.0};
  double max_error{-1.0};
  double control_period{0.002};
  double truth_period{0.002};
  double sample_margin{0.1};
  std::string truth_topic{tt::topics::kTwinTruth};

  /// Scored samples a trajectory must have: errors are scored after the first period, one per truth period.
  [[nodiscard]] std::size_t samples_required() const {
    const double expected = std::floor(static_cast<double>(periods - 1) * period / truth_period + 1e-9);
    return static_cast<std::size_t>(std::ceil(expected * (1.0 - sample_margin) - 1e-9));
  }
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

const char* state_name(tt::GoalState s) {
  switch (s) {
    case tt::GOAL_STATE_ACCEPTED: return "accepted";
    case tt::GOAL_STATE_REJECTED: return "rejected";
    case tt::GOAL_STATE_EXECUTING: return "executing";
    case tt::GOAL_STATE_SUCCEEDED: return "succeeded";
    case tt::GOAL_STATE_ABORTED: return "aborted";
    case tt::GOAL_STATE_CANCELLED: return "cancelled";
  }
  return "unknown";
}

bool terminal(tt::GoalState s) {
  return s == tt::GOAL_STATE_REJECTED || s == tt::GOAL_STATE_SUCCEEDED || s == tt::GOAL_STATE_ABORTED ||
         s == tt::GOAL_STATE_CANCELLED;
}

class Mission {
 public:
  Mission(tt::dds::Node& node, Options options)
      : node_(node),
        options_(std::move(options)),
        descriptions_(node.participant(), std::string(tt::topics::kRigDescription)),
        states_(node.participant(), std::string(tt::topics::kRigState)),
        truth_(node.participant(), options_.truth_topic, std::string(tt::topics::kTwinTruth)),
        setpoints_(node.participant(), std::string(tt::topics::kSetpoint)),
        commands_(node.participant(), std::string(tt::topics::kActuatorCommand)),
        ik_status_(node.participant(), std::string(tt::topics::kIkStatus)),
        statuses_(node.participant(), std::string(tt::topics::kGoalStatus)),
        goals_(node.participant(), std::string(tt::topics::kGoal)),
        control_(node.participant(), std::string(tt::topics::kRigControl)) {
    auto& loop = node_.loop();
    loop.on_data(descriptions_, [this] {
      descriptions_.take_all([this](const tt::RigDescription& d, const auto&) { description_ = d; });
    });
    loop.on_data(setpoints_, [this] {
      setpoints_.take_all([this](const tt::Setpoint& s, const eprosima::fastdds::dds::SampleInfo& info) {
        setpoint_sent_ns_[s.header().seq()] = info.source_timestamp.to_ns();
        if (recorder_ && s.goal_id() == goal_id_)
          recorder_->add_setpoint(s.header().stamp_ns(), s.position_base(), s.velocity_base(), s.acceleration_base(), s.scored());
      });
    });
    loop.on_data(commands_, [this] {
      commands_.take_all([this](const tt::ActuatorCommand& c, const auto&) {
        command_to_setpoint_[c.header().seq()] = c.setpoint_seq();
        if (recorder_) recorder_->add_command(c.header().stamp_ns(), c.length_commanded(), c.length_rate_commanded());
      });
    });
    loop.on_data(states_, [this] {
      states_.take_all([this](const tt::RigState& s, const eprosima::fastdds::dds::SampleInfo& info) {
        state_ = s;
        note_latency(s.last_command_seq(), info.source_timestamp.to_ns());
        if (recorder_)
          recorder_->add_state(s.header().stamp_ns(), s.length_measured(), s.position_estimate_base(), s.pose_valid());
      });
    });
    loop.on_data(truth_, [this] {
      truth_.take_all([this](const tt::TwinTruth& t, const auto&) {
        ++truth_samples_;
        if (recorder_) recorder_->add_truth(t.header().stamp_ns(), t.position_base(), t.actuator_force(), t.cable_tension());
      });
    });
    loop.on_data(ik_status_, [this] {
      ik_status_.take_all([this](const tt::IkStatus& s, const auto&) {
        if (!s.accepted()) {
          ++ik_rejections_;
          if (ik_rejections_ <= 5) node_.log().warn("tt-ik rejected setpoint {}: {}", s.setpoint_seq(), s.reason_text());
        }
      });
    });
    loop.on_data(statuses_, [this] {
      statuses_.take_all([this](const tt::GoalStatus& s, const auto&) {
        if (s.goal_id() == goal_id_) status_ = s;
      });
    });
  }

  int run() {
    const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(options_.timeout));
    if (!node_.loop().run_until([this] { return description_ && state_; }, timeout)) {
      node_.log().error("no rig answered within {} s (is tt-twin or tt-bridge running on this domain?)", options_.timeout);
      return 3;
    }
    node_.log().info("rig: {} with the {} actuator model", description_->backend() == tt::BACKEND_TWIN ? "twin" : "hardware",
                     actuator_name(description_->actuator_model()));
    if (!enable()) return 3;

    nlohmann::json trajectories = nlohmann::json::array();
    bool all_succeeded = true;
    for (const std::string& name : options_.goals) {
      const std::optional<tt::mission::TrajectoryScore> score = run_goal(name);
      if (loop_not_ready_) return 5;  // nothing else can run either; said why in run_goal
      if (!score) {
        all_succeeded = false;
        continue;
      }
      trajectories.push_back(tt::mission::to_json(*score));
    }
    if (!options_.compare.empty()) add_comparison(trajectories);

    std::vector<double> latencies;
    latencies.reserve(latency_us_.size());
    std::size_t late = 0;
    for (const auto& [seq, us] : latency_us_) {
      latencies.push_back(us);
      if (us > options_.control_period * 1e6) ++late;
    }
    nlohmann::json summary{
        {"label", options_.label},
        {"time_base", std::string(tt::dds::to_string(node_.clock().base()))},
        {"rig", {{"backend", description_->backend() == tt::BACKEND_TWIN ? "twin" : "hardware"},
                 {"actuator_model", actuator_name(description_->actuator_model())}}},
        {"trajectories", trajectories},
        {"deadline_misses", late},
        {"deadline_period_s", options_.control_period},
        {"rig_state_deadlines_missed", states_.deadline_missed().total_count},
        {"latency_us", tt::mission::to_json(tt::mission::latency_stats(latencies))},
        {"ik_rejections", ik_rejections_},
        {"truth_samples", truth_samples_}};
    if (!options_.other_rig.empty()) add_rigs(summary);
    std::ofstream(options_.out) << summary.dump(2) << "\n";
    print(summary);
    std::printf("%s\n", std::filesystem::absolute(options_.out).c_str());
    std::fflush(stdout);

    if (!all_succeeded) return 1;
    // A check on no samples passes whatever happened (TwinTruth is best effort): too few is a failure of its own.
    const std::size_t required = options_.samples_required();
    for (const auto& t : trajectories)
      if (t["samples"].get<std::size_t>() < required) {
        node_.log().error("{}: scored {} truth samples, expected at least {} ({} periods of {} s scored after the "
                          "first, one per {} s, less {:.0f}%; {} truth samples on '{}' in all)",
                          t["name"].get<std::string>(), t["samples"].get<std::size_t>(), required,
                          options_.periods - 1, options_.period, options_.truth_period, options_.sample_margin * 100,
                          truth_samples_, options_.truth_topic);
        return 6;
      }
    if (options_.max_error > 0)
      for (const auto& t : trajectories)
        if (!(t["max_error_m"].get<double>() <= options_.max_error)) {
          node_.log().error("{}: max error {} m over the bound {} m", t["name"].get<std::string>(),
                            t["max_error_m"].get<double>(), options_.max_error);
          return 4;
        }
    return 0;
  }

 private:
  static const char* actuator_name(tt::ActuatorModel m) {
    return m == tt::ACTUATOR_MODEL_RIGID ? "rigid" : m == tt::ACTUATOR_MODEL_SERVO ? "servo" : "hydraulic";
  }

  // A state acknowledges every command up to its last_command_seq: one the twin replaced before applying it
  // (it came late) is timed by the same state, so the late ones are counted, not dropped.
  void note_latency(std::uint64_t command_seq, std::int64_t state_sent_ns) {
    if (command_seq <= last_acknowledged_command_) return;
    for (auto c = command_to_setpoint_.upper_bound(last_acknowledged_command_);
         c != command_to_setpoint_.end() && c->first <= command_seq; ++c) {
      const auto s = setpoint_sent_ns_.find(c->second);
      if (s != setpoint_sent_ns_.end() && !latency_us_.contains(c->second))
        latency_us_[c->second] = static_cast<double>(state_sent_ns - s->second) * 1e-3;
    }
    last_acknowledged_command_ = command_seq;
  }

  bool request(tt::RigRequest request, tt::RigMode expected, const char* what) {
    tt::RigControl control;
    control.header().stamp_ns(node_.clock().now_ns());
    control.request(request);
    control.reason("tt-mission");
    control_.wait_for_readers(1, std::chrono::milliseconds(static_cast<int>(options_.timeout * 1000)));
    control_.write(control);
    const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(options_.timeout));
    if (node_.loop().run_until([&] { return state_ && state_->mode() == expected; }, timeout)) return true;
    node_.log().error("the rig did not {} within {} s (mode {}, faults: {})", what, options_.timeout,
                      static_cast<int>(state_->mode()), state_->fault_text());
    return false;
  }

  bool enable() {
    if (state_->mode() == tt::RIG_MODE_ENABLED) return true;
    if (state_->mode() == tt::RIG_MODE_FAULT || state_->mode() == tt::RIG_MODE_ESTOP) {
      node_.log().info("the rig is in fault ({}); resetting it", state_->fault_text());
      if (!request(tt::RIG_REQUEST_RESET, tt::RIG_MODE_DISABLED, "reset")) return false;
    }
    return request(tt::RIG_REQUEST_ENABLE, tt::RIG_MODE_ENABLED, "enable");
  }

  std::optional<tt::mission::TrajectoryScore> run_goal(const std::string& name) {
    tt::Goal goal;
    goal.header().stamp_ns(node_.clock().now_ns());
    // Unique per run: goal_status is transient local and keyed by goal id, so a second tt-mission against the same
    // planner got the first run's final "succeeded" of the same id late and took it for its new goal's.
    goal_id_ = "mission-" + name + "-" + std::to_string(++goal_count_) + "-" + run_token_;
    goal.goal_id(goal_id_);
    goal.period(options_.period);
    goal.number_of_periods(static_cast<unsigned>(options_.periods));
    goal.centre_xy({0.0, 0.0});
    if (name == "eq31") {
      goal.kind(tt::GOAL_KIND_CIRCLE_EQ31);
      goal.radii({0.2, 0.1});
      goal.height(0.4);
    } else if (name == "eq32") {
      goal.kind(tt::GOAL_KIND_LINE_EQ32);
      goal.radii({0.1, 0.0});
      goal.height(0.7);
    } else {
      node_.log().error("unknown goal '{}' (eq31 or eq32)", name);
      return std::nullopt;
    }
    recorder_.emplace(name);
    status_.reset();
    const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(options_.timeout));
    if (!goals_.wait_for_readers(1, std::chrono::duration_cast<std::chrono::milliseconds>(timeout))) {
      node_.log().error("no planner is listening for goals (is tt-planner running?)");
      return std::nullopt;
    }
    // The planner refuses goals until the loop is ready (it has heard from the rig, the rig is enabled, an IK
    // service reports RUNNING); processes started together, or authenticating (secure profile), need a moment.
    const auto give_up = std::chrono::steady_clock::now() +
                         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(options_.ready_timeout));
    std::optional<tt::GoalReason> last_not_ready;  // logged once per reason, not per figure of its text
    for (;;) {
      status_.reset();
      goals_.write(goal);
      node_.log().info("goal '{}': {} for {} periods of {} s", goal_id_, name, options_.periods, options_.period);
      if (!node_.loop().run_until([this] { return status_.has_value(); }, timeout)) {
        node_.log().error("no planner answered goal '{}' within {} s", goal_id_, options_.timeout);
        return std::nullopt;
      }
      // "no rig ...": the planner has not heard from the rig yet; "the rig is disabled": our enable and the goal
      // raced (two writers, no order between them) and the planner has not seen the enabled state yet; "no IK
      // service ready": tt-ik is not up, or still waits for the rig description; "still moving": the platform
      // settles after a fault that caught it mid-motion.
      const std::string& why = status_->reason();
      const bool not_ready = tt::msgs::refused_until_ready(*status_);
      if (!not_ready) break;
      if (status_->reason_code() != last_not_ready)
        node_.log().info("goal '{}' refused for now, sending it again: {}", goal_id_, why);
      last_not_ready = status_->reason_code();
      if (std::chrono::steady_clock::now() > give_up) {
        node_.log().error("the loop was not ready within --ready-timeout {} s: {}", options_.ready_timeout, why);
        loop_not_ready_ = true;
        return std::nullopt;
      }
      node_.loop().run_until([] { return false; }, 200ms);
    }
    // A goal lasts its lead-in, ramps and periods; in wall time that is real seconds, in sim time less.
    const double expected = std::max(status_->duration(), 1.0);
    const auto goal_timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(3.0 * expected + options_.timeout));
    node_.loop().run_until([this] { return status_ && terminal(status_->state()); }, goal_timeout);
    // Let the last truth samples of the goal arrive.
    node_.loop().run_until([] { return false; }, 100ms);
    if (!status_ || status_->state() != tt::GOAL_STATE_SUCCEEDED) {
      node_.log().error("goal '{}' did not succeed: {} {}", goal_id_, status_ ? state_name(status_->state()) : "no answer",
                        status_ ? status_->reason() : "");
      return std::nullopt;
    }
    tt::mission::TrajectoryScore score = recorder_->score(options_.period);
    node_.log().info("goal '{}' succeeded: max error {:.3g} m over {} samples", goal_id_, score.max_error_m, score.samples);
    recorder_.reset();
    return score;
  }

  void add_comparison(nlohmann::json& trajectories) const {
    std::ifstream in(options_.compare);
    nlohmann::json other;
    try {
      other = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
      node_.log().warn("cannot read the comparison summary {}: {}", options_.compare, e.what());
      return;
    }
    for (auto& t : trajectories)
      for (const auto& o : other.value("trajectories", nlohmann::json::array()))
        if (o.value("name", "") == t["name"]) {
          t["max_error_quasistatic_m"] = o["max_error_m"];
          t["rms_error_quasistatic_m"] = o["rms_error_m"];
        }
  }

  void add_rigs(nlohmann::json& summary) const {
    try {
      std::ifstream in(options_.other_rig);
      summary["rigs"] = tt::mission::rigs_section(summary, nlohmann::json::parse(in));
    } catch (const std::exception& e) {
      node_.log().warn("no rigs section: cannot read the other rig's summary {}: {}", options_.other_rig, e.what());
    }
  }

  /// The rigs section as a table, one column per path.
  static void print_rigs(const nlohmann::json& rigs) {
    std::vector<std::string> paths;
    for (const char* path : {"twin", "bridge"})
      if (rigs.contains(path)) paths.emplace_back(path);
    std::printf("\n== the two rig paths (errors in mm; each against its own rig's truth)\n%-44s", "");
    for (const std::string& path : paths)
      std::printf(" %18s", (path + ", " + rigs[path]["time_base"].get<std::string>()).c_str());
    std::printf("\n");
    const std::pair<const char*, const char*> rows[] = {
        {"tracking_error_max_m", "tracking error vs truth, max"},
        {"estimate_error_p50_m", "pose estimate vs truth, p50"},
        {"estimate_error_max_m", "pose estimate vs truth, max"},
        {"following_error_p50_m", "measured - commanded length, p50"},
        {"following_error_max_m", "measured - commanded length, max"},
        {"following_error_change_p99_m", "  its change over a period, p99"},
        {"following_error_change_max_m", "  its change over a period, max"}};
    std::set<std::string> names;
    for (const std::string& path : paths)
      for (const auto& [name, t] : rigs[path]["trajectories"].items()) names.insert(name);
    for (const std::string& name : names)
      for (const auto& [key, text] : rows) {
        std::printf("%-44s", (name + ": " + text).c_str());
        for (const std::string& path : paths) {
          const nlohmann::json& t = rigs[path]["trajectories"];
          if (t.contains(name)) std::printf(" %18.3f", t[name][key].get<double>() * 1e3);
          else std::printf(" %18s", "-");
        }
        std::printf("\n");
      }
    std::printf("%-44s", "deadline misses (latency over the period)");
    for (const std::string& path : paths) std::printf(" %18zu", rigs[path]["deadline_misses"].get<std::size_t>());
    std::printf("\n");
  }

  void print(const nlohmann::json& summary) const {
    std::printf("\n== %s (%s rig, %s actuators, %s time)\n", options_.label.empty() ? "summary" : options_.label.c_str(),
                summary["rig"]["backend"].get<std::string>().c_str(), summary["rig"]["actuator_model"].get<std::string>().c_str(),
                summary["time_base"].get<std::string>().c_str());
    for (const auto& t : summary["trajectories"]) {
      std::printf("%s: max error %.3g m, rms %.3g m", t["name"].get<std::string>().c_str(), t["max_error_m"].get<double>(),
                  t["rms_error_m"].get<double>());
      if (t.contains("max_error_quasistatic_m"))
        std::printf(" (quasi-static IK: max %.3g m)", t["max_error_quasistatic_m"].get<double>());
      std::printf("\n  forces [N]:");
      for (const auto& r : t["force_range_N"]) std::printf(" %.1f-%.1f", r[0].get<double>(), r[1].get<double>());
      std::printf("; min cable tension %.2f N; %zu samples\n", t["min_tension_N"].get<double>(), t["samples"].get<std::size_t>());
    }
    const auto& l = summary["latency_us"];
    std::printf("loop latency setpoint -> command -> state [us]: p50 %.0f, p99 %.0f, max %.0f over %zu cycles; "
                "%zu over %.1f ms\n",
                l["p50"].get<double>(), l["p99"].get<double>(), l["max"].get<double>(), l["count"].get<std::size_t>(),
                summary["deadline_misses"].get<std::size_t>(), options_.control_period * 1e3);
    if (summary.contains("rigs")) print_rigs(summary["rigs"]);
  }

  tt::dds::Node& node_;
  Options options_;
  tt::dds::Reader<tt::RigDescriptionPubSubType> descriptions_;
  tt::dds::Reader<tt::RigStatePubSubType> states_;
  tt::dds::Reader<tt::TwinTruthPubSubType> truth_;
  tt::dds::Reader<tt::SetpointPubSubType> setpoints_;
  tt::dds::Reader<tt::ActuatorCommandPubSubType> commands_;
  tt::dds::Reader<tt::IkStatusPubSubType> ik_status_;
  tt::dds::Reader<tt::GoalStatusPubSubType> statuses_;
  tt::dds::Writer<tt::GoalPubSubType> goals_;
  tt::dds::Writer<tt::RigControlPubSubType> control_;

  std::optional<tt::RigDescription> description_;
  std::optional<tt::RigState> state_;
  std::optional<tt::GoalStatus> status_;
  std::optional<TrajectoryRecorder> recorder_;
  std::string goal_id_;
  bool loop_not_ready_{false};  ///< a goal was still refused as not ready when --ready-timeout passed
  int goal_count_{0};
  std::string run_token_{[] {
    char text[24];
    std::snprintf(text, sizeof text, "%llx", static_cast<unsigned long long>(
                                                 std::chrono::system_clock::now().time_since_epoch().count()));
    return std::string(text);
  }()};
  std::map<std::uint64_t, std::int64_t> setpoint_sent_ns_;
  std::map<std::uint64_t, std::uint64_t> command_to_setpoint_;
  std::map<std::uint64_t, double> latency_us_;
  std::uint64_t last_acknowledged_command_{0};
  std::size_t ik_rejections_{0};
  std::size_t truth_samples_{0};
};

}  // namespace

int main(int argc, char** argv) {
  return tt::dds::run_main("tt-mission", argc, argv, [](tt::dds::MainContext& ctx) {
    tt::cli::Args args(ctx.args);
    if (args.help()) {
      std::printf("%s%s", kUsage, std::string(tt::dds::dds_options_help()).c_str());
      return 0;
    }
    Options options;
    if (auto g = args.value("--goals")) options.goals = split(*g);
    options.periods = static_cast<int>(args.positive("--periods", 3));
    options.period = args.positive("--period", 1.0);
    options.out = args.string("--out", options.out);
    options.compare = args.string("--compare", "");
    options.label = args.string("--label", "");
    options.other_rig = args.string("--other-rig", "");
    options.timeout = args.positive("--timeout", 10.0);
    options.ready_timeout = args.positive("--ready-timeout", options.timeout);
    options.max_error = args.number("--max-error", -1.0);
    options.control_period = args.positive("--control-period", 0.002);
    options.truth_period = args.positive("--truth-period", options.control_period);
    options.sample_margin = args.number("--sample-margin", options.sample_margin);
    if (!(options.sample_margin >= 0.0 && options.sample_margin < 1.0))
      throw std::invalid_argument("--sample-margin: must be in [0, 1)");
    options.truth_topic = args.string("--truth-topic", options.truth_topic);
    if (options.max_error > 0 && options.samples_required() == 0)
      throw std::invalid_argument("--max-error: nothing would be scored (errors are scored after the first period: "
                                  "--periods 2 or more)");
    const auto base = tt::dds::time_base_from(args.value("--time-base"));
    args.finish();
    tt::dds::Node node{{.name = "tt-mission", .dds = ctx.dds, .time_base = base}};
    Mission mission(node, options);
    return mission.run();
  });
}
