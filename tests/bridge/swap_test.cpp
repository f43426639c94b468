// The swap (DESIGN.md §4): deploy/deployments/bridge.json differs from twin.json only in its rig section, and the
// same planner and IK binaries run the eq. 31 goal through either rig. The processes are started exactly as the
// deployment files list them (on test domains 108 and 109), the goal is sent with ttctl, and the centroid each
// rig estimates is compared along the goal. Labels dds, slow (two 7 s goals in wall time).
//
// Bound: the twin runs servo actuators (k_a = 1e5 N/m), the emulator the hydraulic cylinder with its valve and
// position loop, and each is compensated by tt-ik for its own model; both track the same setpoints, so their
// estimates differ by the sum of their tracking errors, sampled at different instants. Measured on this
// machine (load average 8 from parallel builds): each twin estimate is within 2.2..2.4 mm of a bridge estimate
// taken within +-25 ms of the same goal time; at exactly the same goal time max 3.0..4.4 mm, rms 0.4..1.5 mm.
// The test allows 10 mm within +-25 ms (a few ms of scheduling delay shift a path along the circle by 1.5 mm
// per ms; a disagreement about the centroid does not go away with the window).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <fstream>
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
};

/// Starts every process of the deployment (rig first) on `domain`, enables the rig, runs the eq. 31 goal
/// with ttctl and returns the rig's centroid estimates along it.
Trace run_eq31(const fs::path& deployment_file, int domain) {
  const json d = load(deployment_file);
  const fs::path dir = deployment_file.parent_path();
  const std::map<std::string, std::string> env{
      {"TT_DOMAIN_ID", std::to_string(domain)},
      {"TT_DDS_PROFILE_FILE", TT_LOCAL_PROFILE},
      {"TT_TIME_BASE", d.at("time_base").get<std::string>()},
      {"TT_RIG_BACKEND", d.at("rig").at("backend").get<std::string>()},
      {"TT_MECHANISM_FILE", (dir / d.at("mechanism").get<std::string>()).lexically_normal().string()}};
  std::vector<std::unique_ptr<tt::test::ChildProcess>> children;
  auto start = [&](const json& p) {
    std::vector<std::string> args{std::string(TT_BIN_DIR) + "/" + p.at("executable").get<std::string>()};
    for (const auto& a : p.value("args", json::array())) args.push_back(a.get<std::string>());
    children.push_back(std::make_unique<tt::test::ChildProcess>(
        args, env, tt::test::log_path(d.at("name").get<std::string>() + "-" + p.at("name").get<std::string>())));
  };
  for (const auto& p : d.at("rig").at("processes")) start(p);
  for (const auto& p : d.at("processes")) start(p);

  RigPeer peer(domain);
  if (!peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_DISABLED; }, 15s))
    throw std::runtime_error(deployment_file.string() + ": the rig never reported DISABLED");
  peer.request(tt::RIG_REQUEST_ENABLE);
  if (!peer.wait_for([](const tt::RigState& s) { return s.mode() == tt::RIG_MODE_ENABLED; }, 5s))
    throw std::runtime_error(deployment_file.string() + ": the rig did not enable");

  std::vector<std::pair<std::int64_t, tt::Vec3>> states;
  std::unique_ptr<tt::test::ChildProcess> goal;
  // The planner may not have heard from the rig yet (it rejects the goal saying so): ask again, as tt-mission does.
  for (int attempt = 0; attempt < 20; ++attempt) {
    goal = std::make_unique<tt::test::ChildProcess>(
        std::vector<std::string>{TTCTL_PATH, "goal", "circle", "--wait", "--timeout", "10", "--domain",
                                 std::to_string(domain), "--profile-file", TT_LOCAL_PROFILE},
        std::map<std::string, std::string>{}, tt::test::log_path(d.at("name").get<std::string>() + "-ttctl-goal"));
    bool retry = false;
    while (goal->running()) {
      if (goal->output().find("received yet") != std::string::npos) {
        retry = true;
        break;
      }
      if (goal->output().find("\"executing\"") != std::string::npos) break;
      std::this_thread::sleep_for(10ms);
    }
    if (!retry && goal->output().find("received yet") == std::string::npos) break;
    (void)goal->wait(5s);
    std::this_thread::sleep_for(300ms);
  }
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
  std::istringstream lines(goal->output());
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line.front() != '{') continue;
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("state")) continue;
    trace.final_state = j.at("state").get<std::string>();
    if (j.contains("start_stamp_ns")) start_ns = j.at("start_stamp_ns").get<std::int64_t>();
    if (j.contains("duration")) trace.duration = j.at("duration").get<double>();
  }
  for (const auto& [stamp, r] : states) {
    const double t = static_cast<double>(stamp - start_ns) * 1e-9;
    if (t >= 0.0 && t <= trace.duration) trace.r.emplace_back(t, r);
  }
  for (auto it = children.rbegin(); it != children.rend(); ++it) (*it)->stop();
  // Kept beside the logs for a look when the comparison fails.
  std::ofstream csv(tt::test::log_path(d.at("name").get<std::string>() + "-centroid").replace_extension(".csv"));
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

TEST(Swap, Eq31CentroidOfTheBridgeAgreesWithTheTwins) {
  const Trace twin = run_eq31(fs::path(TT_DEPLOYMENTS) / "twin.json", 108);
  const Trace bridge = run_eq31(fs::path(TT_DEPLOYMENTS) / "bridge.json", 109);
  ASSERT_EQ(twin.final_state, "succeeded");
  ASSERT_EQ(bridge.final_state, "succeeded");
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
