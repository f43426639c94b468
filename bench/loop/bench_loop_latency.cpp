// bench_loop_latency: the control loop's latency against the bare transport, in one run (issue 4 item 7).
//
// In wall-clock time at --rate (1 kHz) on the `local` profile it measures, one after the other (or at the same
// time with --concurrent):
//   1. ping-pong: two bench_loop_pingpong processes, a Setpoint out and an ActuatorCommand back with the loop's
//      own QoS, round trip and one-way (SampleInfo.source_timestamp) latency;
//   2. the loop: tt-twin (wall, --rate), tt-ik (dynamic), tt-planner (--rate) and tt-mission running the eq. 31
//      circle; tt-mission measures setpoint -> command -> state from source timestamps (Setpoint seq -> the
//      ActuatorCommand answering it -> the first RigState acknowledging that command), read from its
//      summary.json;
// and prints both, the ratios loop / one-way at p50 and p99, and the deadline misses. With --secure (issue 7
// item 5) the same loop runs a second time in the same bench run with the `secure` profile (DDS Security:
// every process its own certificate and permissions, everything encrypted), and both loops are printed side by
// side with the difference: the cost of security. Not a ctest test: a
// figure, bounded in time, that leaves no process and no /dev/shm/fastrtps_* segment of its own behind.

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/log/Log.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "child_process.hpp"
#include "latency_stats.hpp"
#include "tt/cli/args.hpp"
#include "tt/dds/node.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using tt::test::ChildProcess;

constexpr const char* kUsage = R"(usage: bench_loop_latency [options]

Measures, in wall-clock time on the `local` profile, a plain Fast DDS ping-pong between two processes and the
real loop tt-planner -> tt-ik -> tt-twin (setpoint -> command -> state, as tt-mission measures it), and prints
both with their ratio and the deadline misses. Takes about 15 s; uses DDS domains D (default 110) and D+1.

  --rate HZ            control rate of the planner, the twin and the ping-pong (default 1000)
  --pingpong S         measured ping-pong time (default 5)
  --periods N          periods of the eq. 31 circle (1 s each) the loop runs (default 3)
  --actuator MODEL     the twin's actuator model: servo or hydraulic (default servo)
  --concurrent         run the ping-pong during the loop instead of before it (both then share the CPU)
  --out FILE           also write the figures as JSON
  --work-dir DIR       where the children's logs and results go (default: a new /tmp/bench-loop-*; removed
                       after a successful run unless --keep)
  --keep               keep the work directory
  --bin-dir DIR        where tt-twin, tt-ik, tt-planner, tt-mission, bench_loop_pingpong are (default: the
                       build they were built in)
  --secure             after the local loop, run the same loop with the `secure` profile (domain D+2) and print
                       both side by side; the keystore is made in the work directory by make-keystore.sh
  --keystore DIR       with --secure: use this keystore (deploy/security/make-keystore.sh DIR) instead
  --no-pingpong        leave the ping-pong out (its figures print as 0, count 0)
  --time-base sim      run the loop in sim time (lockstep, as fast as it turns) instead of wall-clock time
)";

/// The profile a loop run uses: the `local` one from the DDS options, or the secure keystore's, where each
/// process has a participant profile of its own (tt_secure_<name>: its certificate and permissions).
struct LoopProfile {
  std::string label;      // "local" or "secure"
  fs::path file;          // the XML profile file
  std::string profile;    // local: the participant profile of every process
  bool secure{false};     // secure: tt_secure_<process> per process
};

struct Options {
  double rate_hz{1000.0};
  double pingpong_s{5.0};
  int periods{3};
  std::string actuator{"servo"};
  bool concurrent{false};
  std::string out;
  std::string work_dir;
  bool keep{false};
  fs::path bin_dir;
  tt::dds::DdsOptions dds;
  bool secure{false};
  bool no_pingpong{false};
  fs::path keystore;  // empty: made in the work directory
  std::string time_base{"wall"};  // of the loop; the ping-pong is always wall-clock
};

/// The participant profile of `process` (tt-twin, tt-ik, tt-planner, tt-mission, or the bench's observer).
std::string profile_for(const LoopProfile& p, const std::string& process) {
  if (!p.secure) return p.profile;
  // The observer reads every topic of the loop: tt-record's grant (subscribe tt/*, publish only tt/health).
  if (process == "bench_loop_latency") return "tt_secure_record";
  return "tt_secure_" + (process.starts_with("tt-") ? process.substr(3) : process);
}

/// The DDS options every child gets: the profile file and name, and its domain.
std::vector<std::string> dds_args(const LoopProfile& p, const std::string& process, int domain) {
  return {"--domain", std::to_string(domain), "--profile", profile_for(p, process), "--profile-file", p.file.string()};
}

LoopProfile local_profile(const Options& o) {
  return {"local", o.dds.profile_file.empty() ? tt::dds::default_profile_file() : o.dds.profile_file, o.dds.profile, false};
}

std::vector<std::string> command(const fs::path& exe, std::vector<std::string> args, const std::vector<std::string>& dds) {
  args.insert(args.begin(), exe.string());
  args.insert(args.end(), dds.begin(), dds.end());
  return args;
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("no result file " + path.string());
  return nlohmann::json::parse(in);
}

std::string exit_text(int status) {
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

/// Waits for `child` to exit within `timeout`, polling the shutdown signal so Ctrl-C ends the bench promptly.
std::optional<int> wait_child(ChildProcess& child, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline && !tt::dds::ShutdownSignal::instance().requested())
    if (auto s = child.wait(100ms)) return s;
  return child.wait(0ms);
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  double l1 = 0, l5 = 0, l15 = 0;
  in >> l1 >> l5 >> l15;
  char text[96];
  std::snprintf(text, sizeof text, "%.2f %.2f %.2f on %u cores", l1, l5, l15, std::thread::hardware_concurrency());
  return text;
}

/// Fast DDS shared-memory files: segments fastrtps_<id> and ports fastrtps_port<N>, each with a lock file
/// <name>_el that a live owner holds. What this run created and nobody holds any more is ours to remove; a
/// segment of another live process is never touched.
std::set<std::string> shm_files() {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec))
    if (e.path().filename().string().rfind("fastrtps_", 0) == 0) names.insert(e.path().filename().string());
  return names;
}

bool held_by_someone(const fs::path& lock_file) {
  const int fd = ::open(lock_file.c_str(), O_RDWR);
  if (fd < 0) return false;
  struct flock probe{};
  probe.l_type = F_WRLCK;
  probe.l_whence = SEEK_SET;
  const bool held = ::fcntl(fd, F_GETLK, &probe) == 0 && probe.l_type != F_UNLCK;
  ::close(fd);
  return held;
}

std::size_t clean_shm(const std::set<std::string>& before) {
  std::size_t removed = 0;
  for (const std::string& name : shm_files()) {
    if (before.count(name) || name.ends_with("_el")) continue;
    const fs::path file = fs::path("/dev/shm") / name, lock = fs::path("/dev/shm") / (name + "_el");
    if (fs::exists(lock) && held_by_someone(lock)) continue;
    std::error_code ec;
    removed += fs::remove(file, ec) ? 1 : 0;
    removed += fs::remove(lock, ec) ? 1 : 0;
  }
  return removed;
}


/// Watches the loop's topics in its own participant and splits setpoint -> command -> state into its two
/// stages, from the same source timestamps tt-mission uses: setpoint -> command is a DDS hop plus tt-ik's
/// work; command -> state is a hop plus the wait for the twin's next tick (it publishes only on its grid).
/// Its chain is a second measurement of tt-mission's figure.
class StageObserver {
 public:
  explicit StageObserver(tt::dds::Node& node)
      : setpoints_(node.participant(), std::string(tt::topics::kSetpoint)),
        commands_(node.participant(), std::string(tt::topics::kActuatorCommand)),
        states_(node.participant(), std::string(tt::topics::kRigState)) {
    node.loop().on_data(setpoints_, [this] {
      setpoints_.take_all([this](const tt::Setpoint& s, const eprosima::fastdds::dds::SampleInfo& info) {
        setpoint_ns_[s.header().seq()] = info.source_timestamp.to_ns();
      });
    });
    node.loop().on_data(commands_, [this] {
      commands_.take_all([this](const tt::ActuatorCommand& c, const eprosima::fastdds::dds::SampleInfo& info) {
        const auto sp = setpoint_ns_.find(c.setpoint_seq());
        if (sp == setpoint_ns_.end()) return;
        command_[c.header().seq()] = {sp->second, info.source_timestamp.to_ns(), 0};
        setpoint_to_command_us_.push_back(static_cast<double>(info.source_timestamp.to_ns() - sp->second) * 1e-3);
      });
    });
    node.loop().on_data(states_, [this] {
      states_.take_all([this](const tt::RigState& st, const eprosima::fastdds::dds::SampleInfo& info) {
        const std::uint64_t seq = st.last_command_seq();
        if (seq == 0 || seq == last_acknowledged_) return;
        last_acknowledged_ = seq;
        const auto c = command_.find(seq);
        if (c == command_.end()) return;
        const std::int64_t t = info.source_timestamp.to_ns();
        c->second.state_ns = t;
        command_to_state_us_.push_back(static_cast<double>(t - c->second.command_ns) * 1e-3);
        chain_us_.push_back(static_cast<double>(t - c->second.setpoint_ns) * 1e-3);
      });
    });
  }

  /// Waits until the planner's setpoints, tt-ik's commands and the twin's states all reach this observer,
  /// i.e. discovery (and with the secure profile authentication and key exchange) is done; false on timeout.
  bool wait_for_loop(std::chrono::milliseconds timeout) const {
    return setpoints_.wait_for_writers(1, timeout) && commands_.wait_for_writers(1, timeout) &&
           states_.wait_for_writers(1, timeout);
  }

  /// One line per command: its seq, and the source timestamps of its setpoint, itself and the state that
  /// acknowledged it (0: superseded by a later command before the twin's tick).
  void write_csv(const fs::path& path) const {
    std::ofstream out(path);
    out << "command_seq,setpoint_ns,command_ns,state_ns\n";
    for (const auto& [seq, c] : command_) out << seq << ',' << c.setpoint_ns << ',' << c.command_ns << ',' << c.state_ns << '\n';
  }

  [[nodiscard]] nlohmann::json result(double period_us) const {
    const auto over = std::count_if(setpoint_to_command_us_.begin(), setpoint_to_command_us_.end(),
                                    [&](double us) { return us > period_us; });
    return {{"setpoint_to_command_over_period", over},
            {"commands_not_acknowledged", command_.size() - command_to_state_us_.size()},
            {"setpoint_to_command_us", tt::bench::latency_stats(setpoint_to_command_us_)},
            {"command_to_state_us", tt::bench::latency_stats(command_to_state_us_)},
            {"setpoint_to_state_us", tt::bench::latency_stats(chain_us_)}};
  }

 private:
  struct Command {
    std::int64_t setpoint_ns, command_ns, state_ns;  // state_ns: 0 when no state acknowledged this command
  };
  tt::dds::Reader<tt::SetpointPubSubType> setpoints_;
  tt::dds::Reader<tt::ActuatorCommandPubSubType> commands_;
  tt::dds::Reader<tt::RigStatePubSubType> states_;
  std::map<std::uint64_t, std::int64_t> setpoint_ns_;  // setpoint seq -> source timestamp
  std::map<std::uint64_t, Command> command_;           // command seq -> its setpoint's and its own timestamps
  std::uint64_t last_acknowledged_{0};
  std::vector<double> setpoint_to_command_us_, command_to_state_us_, chain_us_;
};

/// The two ping-pong processes.
struct PingPong {
  std::unique_ptr<ChildProcess> pong, ping;
};

PingPong start_pingpong(const Options& o, const fs::path& dir, int domain) {
  const fs::path exe = o.bin_dir / "bench_loop_pingpong";
  const std::vector<std::string> common{"--rate", std::to_string(o.rate_hz), "--duration", std::to_string(o.pingpong_s),
                                        "--warmup", "0.5"};
  auto with = [&](std::vector<std::string> a) {
    a.insert(a.end(), common.begin(), common.end());
    return command(exe, a, dds_args(local_profile(o), "bench_loop_pingpong", domain));
  };
  PingPong p;
  p.pong = std::make_unique<ChildProcess>(with({"--role", "pong", "--out", (dir / "pong.json").string()}),
                                          std::map<std::string, std::string>{}, (dir / "pong.log").string());
  p.ping = std::make_unique<ChildProcess>(with({"--role", "ping", "--out", (dir / "ping.json").string()}),
                                          std::map<std::string, std::string>{}, (dir / "ping.log").string());
  return p;
}

/// Waits for both and returns {ping result, pong result}; throws with the child's log path on a failure.
std::pair<nlohmann::json, nlohmann::json> finish_pingpong(PingPong& p, const Options& o, const fs::path& dir) {
  const auto budget = std::chrono::milliseconds(static_cast<std::int64_t>((o.pingpong_s + 25.0) * 1e3));
  const std::optional<int> ping = wait_child(*p.ping, budget);
  std::optional<int> pong = wait_child(*p.pong, 3s);
  if (!pong) pong = p.pong->stop();
  if (!ping) {
    p.ping->stop();
    throw std::runtime_error("the ping process did not finish in time (see " + (dir / "ping.log").string() + ")");
  }
  if (*ping != 0) throw std::runtime_error("the ping process failed, " + exit_text(*ping) + " (see " + (dir / "ping.log").string() + ")");
  if (*pong != 0) throw std::runtime_error("the pong process failed, " + exit_text(*pong) + " (see " + (dir / "pong.log").string() + ")");
  return {read_json(dir / "ping.json"), read_json(dir / "pong.json")};
}

/// CPU time [s] (user + system) of the children this process has waited for so far.
double children_cpu_s() {
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  const auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6; };
  return s(u.ru_utime) + s(u.ru_stime);
}

/// Runs the loop; returns tt-mission's summary and the stage observer's figures (with the CPU time of the
/// four processes). A goal that tt-mission reports as not succeeded (exit 1, e.g. the twin faulted on a late
/// command) still has its latency figures: they are returned with "goal_succeeded": false in the summary.
std::pair<nlohmann::json, nlohmann::json> run_loop(const Options& o, const LoopProfile& profile, const fs::path& dir,
                                                   int domain, const std::function<void()>& on_started) {
  if (profile.secure) {
    // secure.xml repeats local.xml's transport and per-topic profiles (same QoS), which this process loaded for
    // the local run; Fast DDS keeps the first and reports each repeat as an error. Not one here.
    eprosima::fastdds::dds::Log::SetErrorStringFilter(std::regex("^(?!Error adding (profile|the transport) )"));
  }
  const double cpu_before = children_cpu_s();
  tt::dds::DdsOptions observer_dds = o.dds;
  observer_dds.domain_id = domain;
  observer_dds.profile_file = profile.file;
  observer_dds.profile = profile_for(profile, "bench_loop_latency");
  tt::dds::Node node{{.name = "bench_loop_latency", .dds = observer_dds, .time_base = tt::dds::TimeBase::wall,
                      .health_period = std::chrono::milliseconds(0)}};
  StageObserver observer(node);
  // Wakes the loop now and then, so that it sees tt-mission exit even when no sample arrives.
  node.loop().every(50ms, [] {});
  const std::string rate = std::to_string(o.rate_hz);
  const std::string& tb = o.time_base;
  const std::map<std::string, std::string> env{{"TT_TIME_BASE", tb}};
  auto start = [&](const char* name, std::vector<std::string> args) {
    return std::make_unique<ChildProcess>(command(o.bin_dir / name, std::move(args), dds_args(profile, name, domain)), env,
                                          (dir / (std::string(name) + ".log")).string());
  };
  std::vector<std::pair<std::string, std::unique_ptr<ChildProcess>>> services;
  // In sim time the loop turns in lockstep as fast as the processes answer (no rate, no tick to wait for): its
  // latency is the three hops and the work alone, the cleanest figure of what a profile costs per turn.
  services.emplace_back("tt-twin", start("tt-twin", {"--time-base", tb, "--rate", rate, "--actuator", o.actuator,
                                                     "--start", "0,0,0.5"}));
  services.emplace_back("tt-ik", start("tt-ik", {"--time-base", tb, "--mode", "dynamic"}));
  services.emplace_back("tt-planner", start("tt-planner", {"--time-base", tb, "--rate", rate}));
  // tt-mission starts only when the loop is connected: with the secure profile authentication and key
  // exchange take a second or two, and a goal started before tt-ik has the RigDescription is rejected by it and
  // then joined mid-way (a step that faults the twin). Then 1 s more, for the pairs this observer cannot see
  // (tt-ik <- the twin's RigDescription). The same for both profiles.
  if (!observer.wait_for_loop(20s)) throw std::runtime_error("the loop's processes did not connect within 20 s (see " + dir.string() + ")");
  std::this_thread::sleep_for(1s);
  char period[32];
  // A healthy loop answers within two periods: tt-ik's hop in one, and the twin acknowledges the command at
  // its next tick, up to one more. tt-mission counts a state later than that as a deadline miss.
  std::snprintf(period, sizeof period, "%.9g", 2.0 / o.rate_hz);
  const auto mission_start = std::chrono::steady_clock::now();
  auto mission = start("tt-mission", {"--time-base", tb, "--goals", "eq31", "--periods", std::to_string(o.periods),
                                      "--control-period", period, "--label", "bench_loop_latency", "--out",
                                      (dir / "summary.json").string()});
  on_started();
  // The goal lasts its lead-in and ramps plus the periods; discovery and enabling take a few seconds more.
  node.loop().run_until([&] { return !mission->running(); }, std::chrono::seconds(25 + 2 * o.periods));
  const std::optional<int> status = mission->wait(0ms);
  const double mission_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - mission_start).count();
  std::string failed;
  for (auto& [name, child] : services) {
    if (!child->running()) failed += " " + name + " died (" + exit_text(*child->wait(0ms)) + ", see " +
                                     (dir / (name + ".log")).string() + ")";
    else if (const int s = child->stop(); s != 0 && !(WIFSIGNALED(s) && WTERMSIG(s) == SIGTERM))
      spdlog::warn("{} stopped with {}", name, exit_text(s));
  }
  if (!status) {
    mission->stop();
    throw std::runtime_error("tt-mission did not finish in time (see " + (dir / "tt-mission.log").string() + ")" + failed);
  }
  const bool goal_failed = WIFEXITED(*status) && WEXITSTATUS(*status) == 1 && fs::exists(dir / "summary.json");
  if (*status != 0 && !goal_failed)
    throw std::runtime_error("tt-mission failed, " + exit_text(*status) + " (see " + (dir / "tt-mission.log").string() +
                             ")" + failed);
  if (goal_failed)
    spdlog::warn("{} loop: the eq. 31 goal did not succeed (see {}); its latency figures are reported", profile.label,
                 (dir / "tt-mission.log").string());
  observer.write_csv(dir / "stages.csv");
  nlohmann::json summary = read_json(dir / "summary.json");
  summary["goal_succeeded"] = !goal_failed;
  nlohmann::json stages = observer.result(1e6 / o.rate_hz);
  // The four processes' CPU time (all reaped by now) per second of the goal, in % of one core.
  stages["cpu_s"] = children_cpu_s() - cpu_before;
  stages["cpu_percent_of_one_core"] = 100.0 * (children_cpu_s() - cpu_before) / mission_s;
  // Per loop turn (the chain's count): comparable between time bases and loads.
  const auto turns = summary["latency_us"].value("count", std::size_t{0});
  stages["cpu_us_per_turn"] = turns > 0 ? 1e6 * (children_cpu_s() - cpu_before) / static_cast<double>(turns) : 0.0;
  return {summary, stages};
}

double ratio(double loop, double base) { return base > 0.0 ? loop / base : 0.0; }

/// The secure profile's keystore: --keystore, or one made in `dir` by deploy/security/make-keystore.sh.
fs::path make_keystore(const Options& o, const fs::path& dir) {
  if (!o.keystore.empty()) {
    if (!fs::exists(o.keystore / "secure.xml"))
      throw std::invalid_argument("--keystore " + o.keystore.string() + ": no secure.xml (make it with make-keystore.sh)");
    return o.keystore;
  }
  const fs::path keystore = dir / "keystore";
  const std::string script = TT_BENCH_KEYSTORE_SCRIPT;
  ChildProcess maker({"/bin/bash", script, keystore.string(), "--processes", "twin,ik,planner,mission,record"}, {},
                     (dir / "make-keystore.log").string());
  const std::optional<int> status = wait_child(maker, 60s);
  if (!status || *status != 0) {
    if (!status) maker.stop();
    throw std::runtime_error("make-keystore.sh failed (see " + (dir / "make-keystore.log").string() + ")");
  }
  return keystore;
}

/// The local and the secure loop side by side, and the difference: what security costs per loop turn.
void print_secure(const nlohmann::json& local, const nlohmann::json& local_stages, const nlohmann::json& secure,
                  const nlohmann::json& secure_stages) {
  std::printf("\n  the same loop with the secure profile (PKI-DH, access control, AES-GCM on everything), same run:\n");
  std::printf("  %-34s %17s %17s %17s\n", "latency [us]  local | secure", "p50", "p99", "max");
  const auto row = [](const char* what, const nlohmann::json& a, const nlohmann::json& b) {
    std::printf("  %-34s %8.0f|%-8.0f %8.0f|%-8.0f %8.0f|%-8.0f\n", what, a["p50"].get<double>(), b["p50"].get<double>(),
                a["p99"].get<double>(), b["p99"].get<double>(), a["max"].get<double>(), b["max"].get<double>());
  };
  row("loop setpoint -> command -> state", local["latency_us"], secure["latency_us"]);
  row("  (observer) setpoint -> state", local_stages["setpoint_to_state_us"], secure_stages["setpoint_to_state_us"]);
  row("  (observer) setpoint -> command", local_stages["setpoint_to_command_us"], secure_stages["setpoint_to_command_us"]);
  row("  (observer) command -> state", local_stages["command_to_state_us"], secure_stages["command_to_state_us"]);
  const auto diff = [](const nlohmann::json& a, const nlohmann::json& b, const char* q) {
    return b[q].get<double>() - a[q].get<double>();
  };
  std::printf("  cost of security: loop p50 %+.0f us, p99 %+.0f us; tt-ik hop p50 %+.0f us, p99 %+.0f us\n",
              diff(local["latency_us"], secure["latency_us"], "p50"), diff(local["latency_us"], secure["latency_us"], "p99"),
              diff(local_stages["setpoint_to_command_us"], secure_stages["setpoint_to_command_us"], "p50"),
              diff(local_stages["setpoint_to_command_us"], secure_stages["setpoint_to_command_us"], "p99"));
  std::printf("  CPU of the four processes: %% of one core over the goal local %.0f, secure %.0f; per loop turn local %.0f us, "
              "secure %.0f us\n",
              local_stages["cpu_percent_of_one_core"].get<double>(), secure_stages["cpu_percent_of_one_core"].get<double>(),
              local_stages["cpu_us_per_turn"].get<double>(), secure_stages["cpu_us_per_turn"].get<double>());
  if (!local.value("goal_succeeded", true) || !secure.value("goal_succeeded", true))
    std::printf("  goal NOT succeeded in the %s loop (the twin faulted on late commands; figures up to the abort)\n",
                !local.value("goal_succeeded", true) ? (!secure.value("goal_succeeded", true) ? "local and the secure" : "local")
                                                     : "secure");
  std::printf("  secure deadline misses: loop %zu states more than two periods after their setpoint, %zu tt-ik answers "
              "over a period, %zu RigState QoS deadlines\n",
              secure["deadline_misses"].get<std::size_t>(), secure_stages["setpoint_to_command_over_period"].get<std::size_t>(),
              secure.value("rig_state_deadlines_missed", std::size_t{0}));
}

void print_row(const char* what, const nlohmann::json& s) {
  std::printf("  %-34s %9.0f %9.0f %9.0f %8zu\n", what, s["p50"].get<double>(), s["p99"].get<double>(),
              s["max"].get<double>(), s["count"].get<std::size_t>());
}

int run(const Options& o) {
  for (const char* exe : {"tt-twin", "tt-ik", "tt-planner", "tt-mission", "bench_loop_pingpong"})
    if (!fs::exists(o.bin_dir / exe))
      throw std::invalid_argument(std::string(exe) + " not found in " + o.bin_dir.string() + " (--bin-dir)");

  fs::path dir;
  if (o.work_dir.empty()) {
    std::string templ = (fs::temp_directory_path() / "bench-loop-XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("cannot create a work directory in /tmp");
    dir = templ;
  } else {
    dir = o.work_dir;
    fs::create_directories(dir);
  }
  const std::set<std::string> shm_before = shm_files();
  const std::string load_before = load_average();
  const auto t0 = std::chrono::steady_clock::now();
  const int pingpong_domain = o.dds.domain_id, loop_domain = o.dds.domain_id + 1, secure_domain = o.dds.domain_id + 2;

  nlohmann::json ping, pong, summary, stages, secure_summary, secure_stages;
  std::string error;
  try {
    if (o.no_pingpong) {
      // Only the loop(s): placeholders with count 0 where the ping-pong's figures would be.
      const nlohmann::json none = tt::bench::latency_stats({});
      ping = {{"round_trip_us", none}, {"round_trips_over_period", 0}, {"unanswered", 0}, {"timer_overruns", 0}};
      pong = {{"one_way_us", none}};
      std::tie(summary, stages) = run_loop(o, local_profile(o), dir, loop_domain, [] {});
    } else if (o.concurrent) {
      PingPong p;
      std::tie(summary, stages) =
          run_loop(o, local_profile(o), dir, loop_domain, [&] { p = start_pingpong(o, dir, pingpong_domain); });
      std::tie(ping, pong) = finish_pingpong(p, o, dir);
    } else {
      PingPong p = start_pingpong(o, dir, pingpong_domain);
      std::tie(ping, pong) = finish_pingpong(p, o, dir);
      std::tie(summary, stages) = run_loop(o, local_profile(o), dir, loop_domain, [] {});
    }
    if (o.secure) {
      // The same loop, right after, with the secure profile: same machine, same build, same run.
      const fs::path secure_dir = dir / "secure";
      fs::create_directories(secure_dir);
      const LoopProfile secure{"secure", make_keystore(o, secure_dir) / "secure.xml", "", true};
      std::tie(secure_summary, secure_stages) = run_loop(o, secure, secure_dir, secure_domain, [] {});
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string load_after = load_average();
  const std::size_t removed = clean_shm(shm_before);
  if (!error.empty()) {
    spdlog::error("{}; logs kept in {}", error, dir.string());
    return 1;
  }

  const nlohmann::json& rtt = ping["round_trip_us"];
  const nlohmann::json& one_way = pong["one_way_us"];
  const nlohmann::json& loop = summary["latency_us"];
  const double ratio_p50 = ratio(loop["p50"].get<double>(), one_way["p50"].get<double>());
  const double ratio_p99 = ratio(loop["p99"].get<double>(), one_way["p99"].get<double>());
  const double period_ms = 1e3 / o.rate_hz;

  std::printf("bench_loop_latency: loop in %s time, %.0f Hz, profile %s, %s twin, %s\n", o.time_base.c_str(), o.rate_hz,
              o.dds.profile.c_str(),
              o.actuator.c_str(), o.concurrent ? "ping-pong during the loop" : "ping-pong before the loop");
  std::printf("  load average %s before, %s after; %.1f s\n", load_before.c_str(), load_after.c_str(), elapsed_s);
  std::printf("  %-34s %9s %9s %9s %8s\n", "latency [us]", "p50", "p99", "max", "count");
  print_row("ping-pong round trip", rtt);
  print_row("ping-pong one-way", one_way);
  print_row("loop setpoint -> command -> state", loop);
  print_row("  (observer) setpoint -> state", stages["setpoint_to_state_us"]);
  print_row("  (observer) setpoint -> command", stages["setpoint_to_command_us"]);
  print_row("  (observer) command -> state", stages["command_to_state_us"]);
  std::printf("  ratio loop / ping-pong one-way: p50 %.1f, p99 %.1f\n", ratio_p50, ratio_p99);
  std::printf("  deadline misses, period %.3g ms: ping-pong %zu round trips over a period, %zu unanswered, %zu timer overruns;\n"
              "    loop %zu states more than two periods after their setpoint, %zu tt-ik answers over a period,\n"
              "    %zu commands superseded before the twin's tick (not in the chain), %zu RigState QoS deadlines\n",
              period_ms, ping["round_trips_over_period"].get<std::size_t>(), ping["unanswered"].get<std::size_t>(),
              ping["timer_overruns"].get<std::size_t>(), summary["deadline_misses"].get<std::size_t>(),
              stages["setpoint_to_command_over_period"].get<std::size_t>(),
              stages["commands_not_acknowledged"].get<std::size_t>(),
              summary.value("rig_state_deadlines_missed", std::size_t{0}));
  if (!summary["trajectories"].empty() && summary["trajectories"][0]["samples"].get<std::size_t>() > 0)
    std::printf("  eq. 31 tracking in %s time: max error %.3g m, rms %.3g m\n", o.time_base.c_str(),
                summary["trajectories"][0]["max_error_m"].get<double>(), summary["trajectories"][0]["rms_error_m"].get<double>());
  else
    std::printf("  eq. 31 tracking: not scored in wall time (tt-mission pairs truth and setpoints by equal stamps)\n");
  if (o.secure) print_secure(summary, stages, secure_summary, secure_stages);
  std::fflush(stdout);

  if (!o.out.empty()) {
    const nlohmann::json j{{"rate_hz", o.rate_hz},
                           {"time_base", o.time_base},
                           {"profile", o.dds.profile},
                           {"actuator", o.actuator},
                           {"concurrent", o.concurrent},
                           {"load_average_before", load_before},
                           {"load_average_after", load_after},
                           {"pingpong", {{"round_trip_us", rtt}, {"one_way_us", one_way}, {"ping", ping}}},
                           {"loop", {{"latency_us", loop},
                                     {"deadline_misses", summary["deadline_misses"]},
                                     {"rig_state_deadlines_missed", summary.value("rig_state_deadlines_missed", 0)},
                                     {"stages", stages},
                                     {"trajectories", summary["trajectories"]}}},
                           {"ratio", {{"p50", ratio_p50}, {"p99", ratio_p99}}}};
    nlohmann::json out = j;
    if (o.secure)
      out["secure"] = {{"profile", "tt_secure_<process>"},
                       {"latency_us", secure_summary["latency_us"]},
                       {"deadline_misses", secure_summary["deadline_misses"]},
                       {"rig_state_deadlines_missed", secure_summary.value("rig_state_deadlines_missed", 0)},
                       {"stages", secure_stages}};
    std::ofstream(o.out) << out.dump(2) << "\n";
  }
  spdlog::info("removed {} shared-memory files of this run", removed);
  if (o.keep || !o.work_dir.empty()) {
    spdlog::info("logs in {}", dir.string());
  } else {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tt::dds::run_main("bench_loop_latency", argc, argv, [argc, argv](tt::dds::MainContext& ctx) {
    tt::cli::Args args(ctx.args);
    if (args.help()) {
      std::printf("%s%s", kUsage, std::string(tt::dds::dds_options_help()).c_str());
      return 0;
    }
    Options o;
    o.dds = ctx.dds;
    // Domains 110 and 111 unless told otherwise: away from the tests' and the main job's.
    const bool domain_given = std::getenv("TT_DOMAIN_ID") != nullptr ||
                              std::any_of(argv + 1, argv + argc, [](const char* a) { return std::string_view(a).starts_with("--domain"); });
    if (!domain_given) o.dds.domain_id = 110;
    o.rate_hz = args.positive("--rate", o.rate_hz);
    o.pingpong_s = args.positive("--pingpong", o.pingpong_s);
    o.periods = static_cast<int>(args.positive("--periods", o.periods));
    o.actuator = args.string("--actuator", o.actuator);
    o.concurrent = args.flag("--concurrent");
    o.no_pingpong = args.flag("--no-pingpong");
    o.out = args.string("--out", "");
    o.work_dir = args.string("--work-dir", "");
    o.keep = args.flag("--keep");
    o.bin_dir = args.string("--bin-dir", TT_BENCH_BIN_DIR);
    o.keystore = args.string("--keystore", "");
    o.time_base = args.string("--time-base", o.time_base);
    if (o.time_base != "wall" && o.time_base != "sim") throw std::invalid_argument("--time-base: expected wall or sim");
    o.secure = args.flag("--secure") || !o.keystore.empty();
    args.finish();
    if (o.actuator != "servo" && o.actuator != "hydraulic")
      throw std::invalid_argument("--actuator: expected servo or hydraulic");
    if (o.rate_hz > 5000.0) throw std::invalid_argument("--rate: at most 5000 Hz");
    if (o.pingpong_s > 60.0 || o.periods > 30) throw std::invalid_argument("--pingpong at most 60 s, --periods at most 30");
    if (o.dds.domain_id + (o.secure ? 2 : 1) > 232)
      throw std::invalid_argument("--domain: at most 231, or 230 with --secure (this uses D, D+1 and D+2)");
    return run(o);
  });
}
