// The swap (DESIGN.md §4): deploy/deployments/bridge.json differs from twin.json only in its rig section, and the
// same planner and IK binaries run the eq. 31 goal through either rig. The processes are started exactly as the
// deployment files list them (on test domains 108 and 109), the goal is sent with ttctl, and the two paths are
// compared like with like: each rig's truth (tt/twin/truth: tt-twin's, or the test rig tt-rig-emulator's) against
// the other's at the same goal time, each rig's pose estimate (RigState) against the other's, and each path
// against its own truth (the tracking error and the estimate's error, scored by tt-mission's scorecard). Labels
// dds, slow (two 7 s goals in wall time). The bounds are above Eq31BothPathsTrackTheSamePathAndAgree.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <sys/wait.h>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "rig_peer.hpp"
#include "tt/mission/scorecard.hpp"
#include "tt/core/mechanism.hpp"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"

using namespace std::chrono_literals;
using nlohmann::json;
using tt::test::RigPeer;
namespace fs = std::filesystem;

namespace {

json load(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

tt::Vec3 vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

struct Trace {
  /// (goal time: t since the goal's start stamp [s], centroid): the rig's truth and its pose estimate.
  std::vector<std::pair<double, tt::Vec3>> truth;
  std::vector<std::pair<double, tt::Vec3>> estimate;
  double scored_from{0.0};  ///< goal time of the first scored setpoint (the periods start) [s]
  tt::mission::TrajectoryScore score;  ///< the path against its own truth, as the main job scores it
  double duration{0.0};
  std::string final_state;
  std::string reason;  ///< of the last status
};

/// The processes of a deployment, started as the file lists them (rig first) on a test domain; stopped in
/// reverse order when it goes away.
class Stack {
 public:
  /// `extra_emulator_args` are appended to the rig process named rig-emulator (fault injection).
  Stack(const fs::path& deployment_file, int domain, const std::vector<std::string>& extra_emulator_args = {})
      : d_(load(deployment_file)), domain_(domain) {
    for (auto& p : d_.at("rig").at("processes"))
      if (p.at("name") == "rig-emulator")
        for (const auto& a : extra_emulator_args) p["args"].push_back(a);
    const fs::path dir = deployment_file.parent_path();
    env_ = {{"TT_DOMAIN_ID", std::to_string(domain)},
            {"TT_DDS_PROFILE_FILE", TT_LOCAL_PROFILE},
            {"TT_TIME_BASE", d_.at("time_base").get<std::string>()},
            {"TT_RIG_BACKEND", d_.at("rig").at("backend").get<std::string>()},
            {"TT_MECHANISM_FILE", (dir / d_.at("mechanism").get<std::string>()).lexically_normal().string()}};
    for (const auto& p : d_.at("rig").at("processes")) start(p);
    for (const auto& p : d_.at("processes")) start(p);
  }
  /// The process the deployment names `name`.
  tt::test::ChildProcess& process(const std::string& name) { return *children_.at(names_.at(name)); }
  [[nodiscard]] bool has_process(const std::string& name) const { return names_.count(name) != 0; }
  ~Stack() {
    for (auto it = children_.rbegin(); it != children_.rend(); ++it) (*it)->stop();
  }
  Stack(const Stack&) = delete;
  Stack& operator=(const Stack&) = delete;

  [[nodiscard]] std::string name() const { return d_.at("name").get<std::string>(); }
  /// The i-th process of the rig section.
  tt::test::ChildProcess& rig_process(std::size_t i) { return *children_.at(i); }
  /// Starts the i-th rig process again (after a kill), as the file lists it.
  void restart_rig_process(std::size_t i, const std::string& suffix) {
    children_.at(i) = make(d_.at("rig").at("processes").at(i), suffix);
  }

  /// Sends the eq. 31 goal with ttctl (--wait); ttctl sends it again while the planner refuses it because the
  /// loop is not up yet (no rig state, no IK service ready), as tt-mission does. Returns the ttctl process
  /// once the goal executes or ended.
  std::unique_ptr<tt::test::ChildProcess> send_eq31(const std::string& tag) {
    auto goal = std::make_unique<tt::test::ChildProcess>(
        std::vector<std::string>{TTCTL_PATH, "goal", "circle", "--wait", "--wait-ready", "20", "--timeout", "10",
                                 "--domain", std::to_string(domain_), "--profile-file", TT_LOCAL_PROFILE},
        std::map<std::string, std::string>{}, tt::test::log_path(name() + "-ttctl-" + tag));
    while (goal->running() && goal->output().find("\"executing\"") == std::string::npos)
      std::this_thread::sleep_for(10ms);
    return goal;
  }

 private:
  std::unique_ptr<tt::test::ChildProcess> make(const json& p, const std::string& suffix = "") {
    std::vector<std::string> args{std::string(TT_BIN_DIR) + "/" + p.at("executable").get<std::string>()};
    for (const auto& a : p.value("args", json::array())) args.push_back(a.get<std::string>());
    return std::make_unique<tt::test::ChildProcess>(
        args, env_, tt::test::log_path(name() + "-" + p.at("name").get<std::string>() + suffix));
  }
  void start(const json& p) {
    names_[p.at("name").get<std::string>()] = children_.size();
    children_.push_back(make(p));
  }

  json d_;
  int domain_;
  std::map<std::string, std::string> env_;
  std::vector<std::unique_ptr<tt::test::ChildProcess>> children_;
  std::map<std::string, std::size_t> names_;
};

/// The final state, start stamp and duration of a goal from ttctl's JSON lines.
void parse_goal(const std::string& out, Trace& trace, std::int64_t& start_ns) {
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line.front() != '{') continue;
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("state")) continue;
    trace.final_state = j.at("state").get<std::string>();
    trace.reason = j.value("reason", "");
    if (j.contains("start_stamp_ns")) start_ns = j.at("start_stamp_ns").get<std::int64_t>();
    if (j.contains("duration")) trace.duration = j.at("duration").get<double>();
  }
}

void enable(RigPeer& peer, const std::string& what) {
  if (!peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 15s))
    throw std::runtime_error(what + ": the rig never reported DISABLED");
  peer.request(tt::RIG_REQUEST_ENABLE);
  if (!peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_ENABLED; }, 5s))
    throw std::runtime_error(what + ": the rig did not enable");
}

/// Runs the deployment, enables the rig, runs the eq. 31 goal (3 periods of 1 s) and returns what the rig did.
Trace run_eq31(const fs::path& deployment_file, int domain) {
  Stack stack(deployment_file, domain);
  RigPeer peer(domain);
  tt::dds::Participant participant(tt::test::dds_options(domain), "swap-test");
  tt::dds::Reader<tt::TwinTruthPubSubType> truths(participant, std::string(tt::topics::kTwinTruth));
  tt::dds::Reader<tt::SetpointPubSubType> setpoints(participant, std::string(tt::topics::kSetpoint));
  tt::dds::Reader<tt::ActuatorCommandPubSubType> commands(participant, std::string(tt::topics::kActuatorCommand));
  enable(peer, deployment_file.string());
  tt::mission::TrajectoryRecorder recorder("eq31");
  std::map<std::int64_t, tt::Vec3> truth_by_stamp;
  std::map<std::int64_t, tt::Vec3> estimate_by_stamp;
  std::int64_t first_scored_ns = -1;
  const auto drain = [&] {
    truths.take_all([&](const tt::TwinTruth& t, const auto&) {
      truth_by_stamp[t.header().stamp_ns()] = vec(t.position_base());
      recorder.add_truth(t.header().stamp_ns(), t.position_base(), t.actuator_force(), t.cable_tension());
    });
    setpoints.take_all([&](const tt::Setpoint& sp, const auto&) {
      if (sp.scored() && first_scored_ns < 0) first_scored_ns = sp.header().stamp_ns();
      recorder.add_setpoint(sp.header().stamp_ns(), sp.position_base(), sp.velocity_base(), sp.acceleration_base(),
                            sp.scored());
    });
    commands.take_all([&](const tt::ActuatorCommand& c, const auto&) {
      recorder.add_command(c.header().stamp_ns(), c.length_commanded(), c.length_rate_commanded());
    });
  };
  const std::unique_ptr<tt::test::ChildProcess> goal = stack.send_eq31("goal");
  const auto deadline = std::chrono::steady_clock::now() + 40s;
  while (goal->running() && std::chrono::steady_clock::now() < deadline) {
    (void)peer.wait_for(
        [&](const tt::RigState& s) {
          recorder.add_state(s.header().stamp_ns(), s.length_measured(), s.position_estimate_base(), s.pose_valid());
          if (s.pose_valid()) estimate_by_stamp[s.header().stamp_ns()] = vec(s.position_estimate_base());
          return false;
        },
        20ms);
    drain();
  }
  std::this_thread::sleep_for(100ms);  // the goal's last truth samples
  drain();
  Trace trace;
  std::int64_t start_ns = 0;
  parse_goal(goal->output(), trace, start_ns);
  trace.score = recorder.score(1.0);
  // The path is a function of the time since the goal's start stamp (the planner's), on both rigs.
  const auto goal_time = [&](std::int64_t stamp) { return 1e-9 * static_cast<double>(stamp - start_ns); };
  trace.scored_from = goal_time(first_scored_ns);
  for (const auto& [stamp, r] : truth_by_stamp)
    if (start_ns > 0 && stamp >= start_ns) trace.truth.emplace_back(goal_time(stamp), r);
  for (const auto& [stamp, r] : estimate_by_stamp)
    if (start_ns > 0 && stamp >= start_ns) trace.estimate.emplace_back(goal_time(stamp), r);
  // Kept beside the logs for a look when the comparison fails.
  std::ofstream csv(tt::test::log_path(stack.name() + "-centroid").replace_extension(".csv"));
  csv << "series,t,x,y,z\n";
  for (const auto* series : {&trace.truth, &trace.estimate})
    for (const auto& [t, r] : *series)
      csv << (series == &trace.truth ? "truth" : "estimate") << ',' << t << ',' << r[0] << ',' << r[1] << ',' << r[2]
          << '\n';
  return trace;
}

/// The largest distance between `a` and `b` at the same goal time over [from, to]: each sample of `a` against `b`
/// interpolated linearly between its two samples around that time (at most 10 ms apart; else not compared).
/// `compared` counts the samples compared.
// a(t) against b(t + b_shift), b interpolated linearly between its samples.
double worst_disagreement(const std::vector<std::pair<double, tt::Vec3>>& a,
                          const std::vector<std::pair<double, tt::Vec3>>& b, double b_shift, double from, double to,
                          int& compared) {
  double worst = 0.0;
  compared = 0;
  for (const auto& [t_a, r] : a) {
    if (t_a < from || t_a > to) continue;
    const double t = t_a + b_shift;
    const auto after =
        std::lower_bound(b.begin(), b.end(), t, [](const auto& sample, double x) { return sample.first < x; });
    if (after == b.end() || after == b.begin()) continue;
    const auto before = std::prev(after);
    if (after->first - before->first > 0.010) continue;
    const double w = (t - before->first) / (after->first - before->first);
    worst = std::max(worst, (r - ((1.0 - w) * before->second + w * after->second)).norm());
    ++compared;
  }
  return worst;
}

}  // namespace

TEST(Swap, BridgeDeploymentDiffersFromTheTwinOnlyInItsRigSection) {
  json twin = load(fs::path(TT_DEPLOYMENTS) / "twin.json");
  json bridge = load(fs::path(TT_DEPLOYMENTS) / "bridge.json");
  EXPECT_EQ(bridge.at("rig").at("backend"), "bridge");
  std::vector<std::string> executables;
  for (const auto& p : bridge.at("rig").at("processes")) executables.push_back(p.at("executable"));
  EXPECT_EQ(executables, (std::vector<std::string>{"tt-rig-emulator", "tt-bridge"}));
  for (json* j : {&twin, &bridge})
    for (const char* key : {"rig", "name", "description"}) j->erase(key);
  EXPECT_EQ(twin, bridge) << "everything but the rig (and the deployment's name and text) must be the same";
}

// Bounds, from the worst figures this test measured in 9 runs on this 2-core machine shared with other builds
// (load average 9.6..11.5; bridge.json's SCHED_FIFO in force, tt-twin, tt-ik and tt-planner at normal priority),
// each about twice to three times the worst (the run with 2.17 mm on the bridge and the one with 762 twin samples
// were starved runs: the command stream up to 100 ms late, tt-twin behind real time):
constexpr double kTwinTrackingBound = 0.0010;      // [m] servo twin, truth vs path: worst 0.30 mm (starved), else 0.08
constexpr double kBridgeTrackingBound = 0.0010;    // [m] hydraulic emulator, truth vs path: worst 0.25 mm
constexpr double kTruthAgreementBound = 0.0010;    // [m] truth vs truth, same point of the ellipse: worst 0.47 mm
// Each rig's pose estimate (tt::estimation, the model-based one) vs its own truth: worst twin 0.10 mm, bridge
// 1.99 mm in 4 runs at load 5..6 (the quasi-static estimate was 18.3 mm off on both: the platform sways off A = I).
constexpr double kTwinEstimateErrorBound = 0.0003;   // [m]
constexpr double kBridgeEstimateErrorBound = 0.004;  // [m]
constexpr double kEstimateAgreementBound = 0.005;  // [m] estimate vs estimate at the same goal time: worst 1.9 mm
                                                   // (quasi-static), 2.22 mm (model-based)
constexpr std::size_t kSamplesMin = 500;           // of 1000 at 500 Hz over 2 s; worst 762 (tt-twin starved)

// Both rigs keep time on the steady clock and stamp on the wall clock with the offset of the moment
// (dds::wall_ns_of_steady): with an offset taken at start-up, a freshly booted machine's clock slew puts every
// truth tens of milliseconds, and so tens of millimetres at speed, off the planner's stamps.
TEST(Swap, Eq31BothPathsTrackTheSamePathAndAgree) {
  const Trace twin = run_eq31(fs::path(TT_DEPLOYMENTS) / "twin.json", 108);
  const Trace bridge = run_eq31(fs::path(TT_DEPLOYMENTS) / "bridge.json", 109);
  ASSERT_EQ(twin.final_state, "succeeded") << twin.reason;
  ASSERT_EQ(bridge.final_state, "succeeded") << bridge.reason;
  // The same planner plans the same goal; its lead-in starts at each rig's estimate (the bridge's is off its
  // truth by up to 2 mm: the lead-ins differ by a fraction of a millisecond).
  EXPECT_NEAR(twin.duration, bridge.duration, 1e-3);
  // Each path against its own truth, over periods 2 and 3 (500 Hz: 1000 truth samples and states each).
  // Neither goal is run again whatever happened: a run is judged as measured.
  for (const Trace* t : {&twin, &bridge}) {
    EXPECT_GT(t->score.samples, kSamplesMin) << (t == &twin ? "twin" : "bridge");
    EXPECT_GT(t->score.estimate_error_m.count, kSamplesMin) << (t == &twin ? "twin" : "bridge");
  }
  spdlog::info("eq. 31 against its own truth: tracking max twin {:.3f} mm, bridge {:.3f} mm; pose estimate max twin "
               "{:.2f} mm, bridge {:.2f} mm; following error's change over a period p99/max twin {:.3f}/{:.3f} mm, "
               "bridge {:.3f}/{:.3f} mm",
               twin.score.max_error_m * 1e3, bridge.score.max_error_m * 1e3, twin.score.estimate_error_m.max * 1e3,
               bridge.score.estimate_error_m.max * 1e3, twin.score.following_error_change_m.p99 * 1e3,
               twin.score.following_error_change_m.max * 1e3, bridge.score.following_error_change_m.p99 * 1e3,
               bridge.score.following_error_change_m.max * 1e3);
  EXPECT_LT(twin.score.max_error_m, kTwinTrackingBound);
  EXPECT_LT(bridge.score.max_error_m, kBridgeTrackingBound);
  EXPECT_LT(twin.score.estimate_error_m.max, kTwinEstimateErrorBound);
  EXPECT_LT(bridge.score.estimate_error_m.max, kBridgeEstimateErrorBound);
  // Like with like, at the same goal time: truth against truth, estimate against estimate.
  int truths = 0;
  int estimates = 0;
  // Periods 2 and 3, as scored above. Each lead-in starts at its own rig's estimate, so the two lead-ins differ
  // in length by up to a millisecond (a millimetre at this speed): the periodic parts are aligned on the goals'
  // ends, which are the same instant of the ellipse.
  const double from = twin.scored_from + 1.0;
  const double shift = bridge.duration - twin.duration;
  const double truth_gap = worst_disagreement(twin.truth, bridge.truth, shift, from, from + 2.0, truths);
  const double estimate_gap = worst_disagreement(twin.estimate, bridge.estimate, shift, from, from + 2.0, estimates);
  spdlog::info("eq. 31, twin vs bridge at the same point of the ellipse (lead-ins {:.3f} ms apart): truth max {:.3f} "
               "mm over {} samples, estimate max {:.2f} mm over {} samples",
               shift * 1e3, truth_gap * 1e3, truths, estimate_gap * 1e3, estimates);
  EXPECT_GT(truths, static_cast<int>(kSamplesMin));
  EXPECT_GT(estimates, static_cast<int>(kSamplesMin));
  EXPECT_LT(truth_gap, kTruthAgreementBound);
  EXPECT_LT(estimate_gap, kEstimateAgreementBound);
}

TEST(Swap, EmulatorKilledMidGoalAbortsTheGoalAndANewGoalSucceedsAfterReset) {
  Stack stack(fs::path(TT_DEPLOYMENTS) / "bridge.json", 100);
  RigPeer peer(100);
  enable(peer, "bridge.json");
  const std::unique_ptr<tt::test::ChildProcess> goal = stack.send_eq31("goal-killed");
  ASSERT_NE(goal->output().find("\"executing\""), std::string::npos) << goal->output();
  std::this_thread::sleep_for(2s);
  stack.rig_process(0).signal(SIGKILL);  // tt-rig-emulator, mid-goal
  const auto fault = peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_FAULT; }, 3s);
  ASSERT_TRUE(fault);
  EXPECT_NE(fault->fault_flags() & tt::RIG_FAULT_COMMUNICATION, 0U) << fault->fault_text();
  const std::optional<int> status = goal->wait(10s);
  ASSERT_TRUE(status);
  EXPECT_EQ(WEXITSTATUS(*status), 5) << "ttctl exits 5 for an aborted goal: " << goal->output();
  Trace aborted;
  std::int64_t ignored = 0;
  parse_goal(goal->output(), aborted, ignored);
  EXPECT_EQ(aborted.final_state, "aborted");
  // No command is applied after the fault (tt-ik may still send; the bridge refuses).
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(peer.latest()->last_command_seq(), fault->last_command_seq());

  stack.restart_rig_process(0, "-restarted");
  const auto back = peer.wait_for([](const tt::RigState& s) { return s.pose_valid(); }, 6s);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->mode(), tt::RIG_MODE_FAULT) << "reconnected, still in fault until a reset";
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(stack.rig_process(0).output().find("enabled"), std::string::npos);
  peer.request(tt::RIG_REQUEST_RESET);
  enable(peer, "bridge.json after reset");
  const std::unique_ptr<tt::test::ChildProcess> again = stack.send_eq31("goal-after-reset");
  const std::optional<int> again_status = again->wait(30s);
  ASSERT_TRUE(again_status);
  EXPECT_EQ(WEXITSTATUS(*again_status), 0) << again->output();
}

TEST(Swap, SpringBrokenMidGoalFaultsTheBridgeWhileMovingAndAbortsTheGoal) {
  // Spring 0 breaks 4 s after the emulator started: within the 6.8 s eq. 31 goal, which starts 0.5..3 s after
  // the processes do. The actuators are moving fast there, so only the moving check (the measured forces
  // against tt-ik's feed-forward) can see it. Run once: a rig that faulted before the break fails the test,
  // with its cause.
  constexpr double kBreakAt = 4.0;
  const auto t0 = std::chrono::steady_clock::now();
  Stack stack(fs::path(TT_DEPLOYMENTS) / "bridge.json", 144, {"--fault", "break:0@4"});
  RigPeer peer(144);
  enable(peer, "bridge.json");
  const std::unique_ptr<tt::test::ChildProcess> goal = stack.send_eq31("goal-spring");
  ASSERT_NE(goal->output().find("\"executing\""), std::string::npos) << goal->output();
  ASSERT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), kBreakAt - 0.5)
      << "start-up too slow for a mid-goal break";
  std::optional<tt::RigState> before;
  const auto fault = peer.wait_for(
      [&](const tt::RigState& s) {
        if (s.mode() != tt::RIG_MODE_FAULT) before = s;
        return s.mode() == tt::RIG_MODE_FAULT;
      },
      15s);
  const auto arrived = std::chrono::system_clock::now();
  ASSERT_TRUE(fault) << stack.rig_process(1).output();
  const auto broken = tt::test::logged_at(stack.rig_process(0), "fault injected");
  ASSERT_TRUE(broken) << "the rig faulted before the spring broke: " << fault->fault_text();
  const double detected = tt::test::seconds_between(*broken, arrived);
  spdlog::info("spring broken mid-goal reported {:.3f} s after it broke: {}", detected, fault->fault_text());
  EXPECT_EQ(fault->fault_flags(), tt::RIG_FAULT_FORCE_LIMIT) << fault->fault_text();
  EXPECT_NE(fault->fault_text().find("feed-forward while moving"), std::string::npos) << fault->fault_text();
  ASSERT_TRUE(before);
  const tt::Vec3 rate(before->length_rate_measured()[0], before->length_rate_measured()[1],
                      before->length_rate_measured()[2]);
  EXPECT_GT(rate.cwiseAbs().maxCoeff(), 0.05) << "the goal was moving when the fault came";
  EXPECT_GT(detected, 0.1 - 0.01);
  EXPECT_LT(detected, 0.1 + 0.5);
  const std::optional<int> status = goal->wait(10s);
  ASSERT_TRUE(status);
  EXPECT_EQ(WEXITSTATUS(*status), 5) << "ttctl exits 5 for an aborted goal: " << goal->output();
}
