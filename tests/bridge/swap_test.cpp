// The swap (DESIGN.md §4): deploy/deployments/bridge.json differs from twin.json only in its rig section, and the
// same planner and IK binaries run the eq. 31 goal through either rig. The processes are started exactly as the
// deployment files list them (on test domains 108 and 109), the goal is sent with ttctl, and the centroid each
// rig estimates is compared along the goal. Labels dds, slow (two 7 s goals in wall time).
//
// Bound: the twin runs servo actuators (k_a = 1e5 N/m), the emulator the hydraulic cylinder with its valve and
// position loop, and each is compensated by tt-ik for its own model; both track the same setpoints, so their
// estimates differ by the sum of their tracking errors, sampled at different instants. Measured on this
// machine (load average 7..9 from parallel builds): each twin estimate is within 1.7..5.3 mm of a bridge estimate
// taken within +-25 ms of the same goal time; at exactly the same goal time max 2.2..6.7 mm, rms 0.4..1.5 mm.
// The test allows 10 mm within +-25 ms (a few ms of scheduling delay shift a path along the circle by 1.5 mm
// per ms; a disagreement about the centroid does not go away with the window).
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
#include "tt/core/mechanism.hpp"

using namespace std::chrono_literals;
using nlohmann::json;
using tt::test::RigPeer;
namespace fs = std::filesystem;

namespace {

constexpr double kAgreementBound = 0.010;  // [m]
constexpr double kTimeWindow = 0.025;      // [s]

json load(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

struct Trace {
  std::vector<std::pair<double, tt::Vec3>> r;  // (t since goal start [s], centroid estimate)
  double duration{0.0};
  std::string final_state;
  std::string reason;  ///< of the last status
  /// tt-ik restarted the feed-forward at rest mid-goal because the setpoint stream had a gap (planner or IK
  /// starved for more than its --max-gap): the command path then is no longer the goal's, on either rig.
  bool setpoints_starved{false};
  /// The rig process itself fell behind real time: tt-twin logged skipped ticks, or the emulated controller's
  /// host watchdog saw tt-bridge silent for 0.1 s.
  bool rig_starved{false};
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

/// Runs the deployment, enables the rig, runs the eq. 31 goal and returns the rig's centroid estimates.
Trace run_eq31(const fs::path& deployment_file, int domain) {
  Stack stack(deployment_file, domain);
  RigPeer peer(domain);
  enable(peer, deployment_file.string());
  std::vector<std::pair<std::int64_t, tt::Vec3>> states;
  const std::unique_ptr<tt::test::ChildProcess> goal = stack.send_eq31("goal");
  const auto deadline = std::chrono::steady_clock::now() + 40s;
  while (goal->running() && std::chrono::steady_clock::now() < deadline) {
    (void)peer.wait_for(
        [&](const tt::RigState& s) {
          if (s.pose_valid())
            states.emplace_back(s.header().stamp_ns(), tt::Vec3(s.position_estimate_base()[0],
                                                                s.position_estimate_base()[1],
                                                                s.position_estimate_base()[2]));
          return false;
        },
        50ms);
  }
  Trace trace;
  std::int64_t start_ns = 0;
  parse_goal(goal->output(), trace, start_ns);
  trace.setpoints_starved = stack.process("ik").output().find("feed-forward started at rest (gap of") != std::string::npos;
  trace.rig_starved = trace.reason.find("host watchdog") != std::string::npos ||
                      (stack.has_process("twin") &&
                       stack.process("twin").output().find("integration slower than real time") != std::string::npos);
  for (const auto& [stamp, r] : states) {
    const double t = static_cast<double>(stamp - start_ns) * 1e-9;
    if (t >= 0.0 && t <= trace.duration) trace.r.emplace_back(t, r);
  }
  // Kept beside the logs for a look when the comparison fails.
  std::ofstream csv(tt::test::log_path(stack.name() + "-centroid").replace_extension(".csv"));
  csv << "t,x,y,z\n";
  for (const auto& [t, r] : trace.r) csv << t << ',' << r[0] << ',' << r[1] << ',' << r[2] << '\n';
  return trace;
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

/// run_eq31, again (at most 3 runs) when a goal that did not succeed was starved of CPU, upstream of the rig or
/// in it, as its processes logged: a rig's command stream stalled past its timeout; tt-ik restarted the
/// feed-forward at rest after a gap in the setpoints (which on a 1 Hz circle leaves the platform ringing at its
/// 4-8 Hz modes until a cable goes slack: here 2.6 s after a restart 1.6 s into the goal); tt-twin skipped
/// ticks (it then integrates a stale command over them: slack 0.4 s later, seen once); or the emulated
/// controller's host watchdog saw tt-bridge silent for 0.1 s. On this host, loaded by parallel builds, any
/// process can be starved for 0.1..0.2 s; the rules that then fault the rig are working, and the run says
/// nothing about how the rigs agree. A goal that succeeded, whatever its agreement, and any other abort are
/// returned as they are.
Trace run_eq31_unstarved(const fs::path& deployment_file, int domain) {
  Trace trace;
  for (int attempt = 0; attempt < 3; ++attempt) {
    trace = run_eq31(deployment_file, domain);
    if (trace.final_state == "succeeded") break;
    const bool stalled = trace.reason.find("no command for") != std::string::npos;
    if (!stalled && !trace.setpoints_starved && !trace.rig_starved) break;
    spdlog::warn("{}: goal {} after CPU starvation ({}; {}); running it again", deployment_file.string(),
                 trace.final_state,
                 stalled                    ? "command stream stalled"
                 : trace.setpoints_starved ? "tt-ik restarted the feed-forward after a setpoint gap"
                                           : "the rig process fell behind real time",
                 trace.reason);
  }
  return trace;
}

TEST(Swap, Eq31CentroidOfTheBridgeAgreesWithTheTwins) {
  const Trace twin = run_eq31_unstarved(fs::path(TT_DEPLOYMENTS) / "twin.json", 108);
  const Trace bridge = run_eq31_unstarved(fs::path(TT_DEPLOYMENTS) / "bridge.json", 109);
  ASSERT_EQ(twin.final_state, "succeeded") << twin.reason;
  ASSERT_EQ(bridge.final_state, "succeeded") << bridge.reason;
  ASSERT_GT(twin.r.size(), 1000U);
  ASSERT_GT(bridge.r.size(), 1000U);
  // The same planner plans the same goal; its lead-in starts at each rig's estimate (um apart).
  EXPECT_NEAR(twin.duration, bridge.duration, 1e-3);
  // Each twin sample against the bridge's estimates within +-kTimeWindow of the same goal time: both run in
  // wall time on a loaded two-core machine, where a process delayed by a few ms shifts its whole path along
  // the circle (1.5 mm per ms at eq. 31's speed) without the rigs disagreeing about where the centroid went.
  double worst = 0.0;
  double worst_same_time = 0.0;
  double sum_sq = 0.0;
  int n = 0;
  for (const auto& [t, r_twin] : twin.r) {
    const auto lo = std::lower_bound(bridge.r.begin(), bridge.r.end(), t - kTimeWindow,
                                     [](const auto& sample, double x) { return sample.first < x; });
    const auto at = std::lower_bound(bridge.r.begin(), bridge.r.end(), t,
                                     [](const auto& sample, double x) { return sample.first < x; });
    if (lo == bridge.r.end() || at == bridge.r.end() || std::abs(at->first - t) > 0.005) continue;
    double nearest = (at->second - r_twin).norm();
    worst_same_time = std::max(worst_same_time, nearest);
    sum_sq += nearest * nearest;
    for (auto it = lo; it != bridge.r.end() && it->first <= t + kTimeWindow; ++it)
      nearest = std::min(nearest, (it->second - r_twin).norm());
    worst = std::max(worst, nearest);
    ++n;
  }
  ASSERT_GT(n, 1000);
  spdlog::info("eq. 31, bridge vs twin centroid estimate over {} samples: max {:.2f} mm within +-{:.0f} ms; at the "
               "same goal time max {:.2f} mm, rms {:.2f} mm",
               n, worst * 1e3, kTimeWindow * 1e3, worst_same_time * 1e3, std::sqrt(sum_sq / n) * 1e3);
  EXPECT_LT(worst, kAgreementBound);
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
  // against tt-ik's feed-forward) can see it. A run whose rig faulted before the break for another cause (a
  // command stream starved on this loaded host: the command timeout) says nothing about the check; it is run
  // again, at most 3 times.
  constexpr double kBreakAt = 4.0;
  for (int attempt = 0; attempt < 3; ++attempt) {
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
    if (!broken && (fault->fault_flags() & tt::RIG_FAULT_FORCE_LIMIT) == 0) {
      spdlog::warn("rig faulted before the spring broke ({}); running it again", fault->fault_text());
      continue;
    }
    ASSERT_TRUE(broken) << stack.rig_process(0).output();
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
    return;
  }
  FAIL() << "the rig faulted before the spring broke in 3 runs";
}
