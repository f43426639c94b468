#pragma once
// The test's side of the rig topics: reads tt/rig/state, writes tt/rig/control and (as a fake tt-ik)
// tt/ik/command; starts tt-rig-emulator and tt-bridge as child processes on a given domain and port.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <iomanip>
#include <sstream>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <thread>

#include "child_process.hpp"
#include "tt/dds/clock.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace tt::test {

using namespace std::chrono_literals;

inline dds::DdsOptions dds_options(int domain) {
  dds::DdsOptions options;
  options.profile_file = TT_LOCAL_PROFILE;
  options.domain_id = domain;
  return options;
}

inline std::filesystem::path log_path(const std::string& name) {
  return std::string(TT_TEST_LOG_DIR) + "/" + name + ".log";
}

/// Waits until the child's log contains `text`.
inline bool wait_for_log(const ChildProcess& p, const std::string& text, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (p.output().find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

/// When the child logged the first line containing `text`, from the line's timestamp (our log pattern,
/// "YYYY-MM-DDTHH:MM:SS.mmm", local time), or nullopt: the instant a fault was really injected, whatever the
/// child's start-up took.
inline std::optional<std::chrono::system_clock::time_point> logged_at(const ChildProcess& p, const std::string& text) {
  const std::string out = p.output();
  const auto hit = out.find(text);
  if (hit == std::string::npos) return std::nullopt;
  const auto line = out.rfind('\n', hit);
  const std::string stamp = out.substr(line == std::string::npos ? 0 : line + 1, 23);
  std::tm tm{};
  std::istringstream in(stamp.substr(0, 19));
  in >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  if (in.fail() || stamp.size() < 23 || stamp[19] != '.') return std::nullopt;
  tm.tm_isdst = -1;
  const std::time_t seconds = std::mktime(&tm);
  if (seconds == static_cast<std::time_t>(-1)) return std::nullopt;
  return std::chrono::system_clock::from_time_t(seconds) + std::chrono::milliseconds(std::stoi(stamp.substr(20, 3)));
}

/// Seconds from `from` to `to`.
inline double seconds_between(std::chrono::system_clock::time_point from, std::chrono::system_clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

inline std::unique_ptr<ChildProcess> start_emulator(const std::string& name, int port, std::vector<std::string> extra = {}) {
  // Real-time priority, as deploy/deployments/bridge.json runs it (a servo controller has its own CPU).
  std::vector<std::string> args{TT_RIG_EMULATOR, "--port", std::to_string(port), "--realtime", "20"};
  // No truth unless asked for (with a domain): these tests share domain 0's default.
  if (std::find(extra.begin(), extra.end(), "--truth-rate") == extra.end()) {
    args.emplace_back("--truth-rate");
    args.emplace_back("0");
  }
  args.insert(args.end(), extra.begin(), extra.end());
  auto p = std::make_unique<ChildProcess>(args, std::map<std::string, std::string>{}, log_path(name));
  if (!wait_for_log(*p, "listening 127.0.0.1:", 10s)) throw std::runtime_error("emulator did not listen: " + p->output());
  return p;
}

inline std::unique_ptr<ChildProcess> start_bridge(const std::string& name, int domain, int port,
                                                  std::vector<std::string> extra = {},
                                                  const std::string& heartbeat_timeout = "0.25") {
  // The emulator shares a loaded test host: 0.25 s of heartbeat, as deploy/deployments/bridge.json allows.
  std::vector<std::string> args{TT_BRIDGE, "--controller", "127.0.0.1:" + std::to_string(port), "--domain",
                                std::to_string(domain), "--profile-file", TT_LOCAL_PROFILE, "--heartbeat-timeout", heartbeat_timeout,
                                "--realtime", "10"};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<ChildProcess>(args, std::map<std::string, std::string>{}, log_path(name));
}

class RigPeer {
 public:
  explicit RigPeer(int domain)
      : participant_(dds_options(domain), "bridge-test"),
        states_(participant_, std::string(topics::kRigState)),
        descriptions_(participant_, std::string(topics::kRigDescription)),
        control_(participant_, std::string(topics::kRigControl)),
        commands_(participant_, std::string(topics::kActuatorCommand)) {}

  /// The first state (from now on) that satisfies pred, or nullopt at the timeout.
  std::optional<RigState> wait_for(const std::function<bool(const RigState&)>& pred, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      std::optional<RigState> hit;
      states_.take_all([&](const RigState& s, const auto&) {
        latest_ = s;
        if (!hit && pred(s)) hit = s;
      });
      if (hit) return hit;
      std::this_thread::sleep_for(2ms);
    }
    return std::nullopt;
  }
  /// Drains what arrived; the latest state seen.
  std::optional<RigState> latest() {
    states_.take_all([&](const RigState& s, const auto&) { latest_ = s; });
    return latest_;
  }
  std::optional<RigDescription> description(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::optional<RigDescription> d;
    while (!d && std::chrono::steady_clock::now() < deadline) {
      descriptions_.take_all([&](const RigDescription& x, const auto&) { d = x; });
      std::this_thread::sleep_for(5ms);
    }
    return d;
  }

  /// The rig's command reader is matched: what stream() writes reaches it (a check that nothing was applied
  /// then means something).
  bool commands_reach_the_rig(std::chrono::milliseconds timeout) { return commands_.wait_for_readers(1, timeout); }

  void request(RigRequest r) {
    control_.wait_for_readers(1, 5s);
    RigControl c;
    c.request(r);
    c.reason("tt_bridge_process_test");
    control_.write(c);
  }

  /// Writes commands at 500 Hz for `duration`: l(t) = l0 + rate t. The feed-forward force is 80 N, or, with
  /// `stiffness` > 0, the unloaded statics' f = k l (the quasi-static truth of a slow pure translation).
  /// Stops early once `stop` becomes true. Returns the seq of the last one.
  std::uint64_t stream(const std::array<double, 3>& l0, double rate, std::chrono::milliseconds duration,
                       double stiffness = 0.0, const std::atomic<bool>* stop = nullptr) {
    const auto start = std::chrono::steady_clock::now();
    for (auto next = start; next - start < duration && !(stop != nullptr && stop->load()); next += 2ms) {
      std::this_thread::sleep_until(next);
      const double t = std::chrono::duration<double>(next - start).count();
      ActuatorCommand c;
      c.header().stamp_ns(dds::wall_now_ns());  // for now, as tt-ik stamps a command with its setpoint's time
      const std::array<double, 3> l{l0[0] + rate * t, l0[1] + rate * t, l0[2] + rate * t};
      c.length_commanded(l);
      c.length_rate_commanded({rate, rate, rate});
      if (stiffness > 0.0)
        c.force_feedforward({stiffness * l[0], stiffness * l[1], stiffness * l[2]});
      else
        c.force_feedforward({80.0, 80.0, 80.0});
      commands_.write(c);
    }
    return commands_.last_seq();
  }

 private:
  dds::Participant participant_;
  dds::Reader<RigStatePubSubType> states_;
  dds::Reader<RigDescriptionPubSubType> descriptions_;
  dds::Writer<RigControlPubSubType> control_;
  dds::Writer<ActuatorCommandPubSubType> commands_;
  std::optional<RigState> latest_{};
};

inline bool mode_is(const RigState& s, RigMode m) { return s.mode() == m; }

}  // namespace tt::test
