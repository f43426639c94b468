// bench_loop_pingpong: the transport baseline of bench_loop_latency. One process pings at a fixed rate, the
// other answers every ping at once; nothing else happens in either, so what they measure is what Fast DDS and
// our plumbing cost per hop, and the control loop's figures can be read as a multiple of it.
//
// It deliberately uses what the real processes use: tt::dds Writer/Reader and WaitLoop, the `local` profile,
// the same generated types (a tt::Setpoint out, a tt::ActuatorCommand back, the sizes the loop sends) and the
// same per-topic QoS (the data_writer/data_reader profiles of tt/plan/setpoint and tt/ik/command). Only the
// topic names differ (bench/loop/ping, bench/loop/pong), so a ping-pong never feeds a live tt-ik or rig.
//
//   ping: every 1/rate s writes a Setpoint; on each answer, round trip = steady-clock time of the answer's
//         take - steady-clock time of the write. Writes --out (JSON) when done.
//   pong: on each Setpoint writes an ActuatorCommand with setpoint_seq = the ping's header.seq; one-way =
//         system-clock time of the take - the ping's SampleInfo.source_timestamp (the same clock on one
//         host, the same stamp tt-mission uses for the loop). Writes --out when the last ping arrived or on
//         SIGTERM.
// Samples in the first --warmup seconds (matching, first-allocation, page faults) are not counted.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "latency_stats.hpp"
#include "tt/cli/args.hpp"
#include "tt/dds/clock.hpp"
#include "tt/dds/node.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/SetpointPubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace {

constexpr const char* kUsage = R"(usage: bench_loop_pingpong --role ping|pong [options]

The Fast DDS ping-pong baseline of bench_loop_latency (which starts both roles; run by hand only to debug).

  --role ping|pong     ping writes at --rate and measures round trips; pong answers and measures one-way
  --rate HZ            ping rate (default 1000)
  --duration S         measured time after the warm-up (default 5)
  --warmup S           time not counted at the start (default 0.5)
  --out FILE           JSON result (ping: round trips; pong: one-way latencies)
  --timeout S          how long to wait for the peer to match (default 10)
)";

constexpr const char* kPingTopic = "bench/loop/ping";
constexpr const char* kPongTopic = "bench/loop/pong";

struct Options {
  std::string role;
  double rate_hz{1000.0};
  double duration_s{5.0};
  double warmup_s{0.5};
  std::string out;
  double timeout_s{10.0};

  [[nodiscard]] std::uint64_t warmup_pings() const { return static_cast<std::uint64_t>(warmup_s * rate_hz); }
  [[nodiscard]] std::uint64_t total_pings() const {
    return warmup_pings() + static_cast<std::uint64_t>(duration_s * rate_hz);
  }
  [[nodiscard]] std::chrono::nanoseconds period() const {
    return std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_hz));
  }
};


void write_json(const std::string& path, const nlohmann::json& j) {
  if (path.empty()) {
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  std::ofstream out(path);
  if (!(out << j.dump(2) << "\n")) throw std::runtime_error("--out " + path + ": cannot write");
}

int run_ping(tt::dds::Node& node, const Options& o) {
  tt::dds::Writer<tt::SetpointPubSubType> pings(node.participant(), kPingTopic, std::string(tt::topics::kSetpoint));
  tt::dds::Reader<tt::ActuatorCommandPubSubType> pongs(node.participant(), kPongTopic,
                                                       std::string(tt::topics::kActuatorCommand));
  const auto timeout = std::chrono::milliseconds(static_cast<std::int64_t>(o.timeout_s * 1e3));
  if (!pings.wait_for_readers(1, timeout) || !pongs.wait_for_writers(1, timeout)) {
    node.log().error("no pong peer matched within {} s", o.timeout_s);
    return 3;
  }

  std::map<std::uint64_t, std::int64_t> sent_steady_ns;  // ping seq -> steady time of its write
  std::vector<double> round_trip_us;
  round_trip_us.reserve(o.total_pings());
  std::uint64_t answered{0};
  std::uint64_t late{0};  // measured round trips longer than one period: the answer missed the next ping
  const double period_us = 1e6 / o.rate_hz;

  tt::Setpoint ping;
  ping.goal_id("bench-loop-pingpong");
  ping.position_base({0.0, 0.0, 0.5});
  node.loop().every(o.period(), [&] {
    if (pings.last_seq() >= o.total_pings()) return;
    ping.header().stamp_ns(tt::dds::wall_now_ns());
    const std::int64_t t = tt::dds::steady_now_ns();
    if (pings.write(ping)) sent_steady_ns.emplace(pings.last_seq(), t);
  });
  node.loop().on_data(pongs, [&] {
    pongs.take_all([&](const tt::ActuatorCommand& c, const auto&) {
      const std::int64_t now = tt::dds::steady_now_ns();
      const auto it = sent_steady_ns.find(c.setpoint_seq());
      if (it == sent_steady_ns.end()) return;
      ++answered;
      if (c.setpoint_seq() > o.warmup_pings()) {
        const double us = static_cast<double>(now - it->second) * 1e-3;
        round_trip_us.push_back(us);
        if (us > period_us) ++late;
      }
      sent_steady_ns.erase(it);
    });
  });
  // Every ping written and answered, or the answers to the last ones are a second overdue.
  const auto budget = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(o.warmup_s + o.duration_s + 1.0));
  node.loop().run_until([&] { return answered >= o.total_pings(); }, budget);

  const std::uint64_t written = pings.last_seq();
  nlohmann::json j{{"role", "ping"},
                   {"rate_hz", o.rate_hz},
                   {"pings_written", written},
                   {"pings_measured", written > o.warmup_pings() ? written - o.warmup_pings() : 0},
                   {"unanswered", written - answered},
                   {"round_trips_over_period", late},
                   {"timer_overruns", node.loop().overruns()},
                   {"round_trip_us", tt::bench::latency_stats(std::move(round_trip_us))}};
  write_json(o.out, j);
  if (written < o.total_pings() || answered < written) {
    node.log().error("{} of {} pings written, {} answered", written, o.total_pings(), answered);
    return 1;
  }
  return 0;
}

int run_pong(tt::dds::Node& node, const Options& o) {
  tt::dds::Reader<tt::SetpointPubSubType> pings(node.participant(), kPingTopic, std::string(tt::topics::kSetpoint));
  tt::dds::Writer<tt::ActuatorCommandPubSubType> pongs(node.participant(), kPongTopic,
                                                       std::string(tt::topics::kActuatorCommand));
  std::vector<double> one_way_us;
  one_way_us.reserve(o.total_pings());
  std::uint64_t last_seq{0};
  tt::ActuatorCommand pong;
  node.loop().on_data(pings, [&] {
    pings.take_all([&](const tt::Setpoint& s, const eprosima::fastdds::dds::SampleInfo& info) {
      const std::int64_t taken = tt::dds::wall_now_ns();
      pong.header().stamp_ns(s.header().stamp_ns());
      pong.setpoint_seq(s.header().seq());
      pong.setpoint_stamp_ns(s.header().stamp_ns());
      pongs.write(pong);
      last_seq = s.header().seq();
      if (last_seq > o.warmup_pings())
        one_way_us.push_back(static_cast<double>(taken - info.source_timestamp.to_ns()) * 1e-3);
      if (last_seq >= o.total_pings()) node.stop();
    });
  });
  node.run();
  // Let the last answers be acknowledged before the writer goes away.
  pongs.wait_for_acknowledgments(std::chrono::milliseconds(500));
  write_json(o.out, {{"role", "pong"}, {"last_ping_seq", last_seq}, {"one_way_us", tt::bench::latency_stats(std::move(one_way_us))}});
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tt::dds::run_main("bench-loop-pingpong", argc, argv, [](tt::dds::MainContext& ctx) {
    tt::cli::Args args(ctx.args);
    if (args.help()) {
      std::printf("%s%s", kUsage, std::string(tt::dds::dds_options_help()).c_str());
      return 0;
    }
    Options o;
    o.role = args.string("--role", "");
    o.rate_hz = args.positive("--rate", o.rate_hz);
    o.duration_s = args.positive("--duration", o.duration_s);
    o.warmup_s = args.number("--warmup", o.warmup_s);
    o.out = args.string("--out", "");
    o.timeout_s = args.positive("--timeout", o.timeout_s);
    args.finish();
    if (o.role != "ping" && o.role != "pong") throw std::invalid_argument("--role: expected ping or pong");
    if (o.warmup_s < 0.0) throw std::invalid_argument("--warmup: must be >= 0");
    if (o.rate_hz > 20000.0) throw std::invalid_argument("--rate: at most 20000 Hz");
    tt::dds::Node node{{.name = "bench-loop-" + o.role, .dds = ctx.dds, .time_base = tt::dds::TimeBase::wall,
                        .health_period = std::chrono::milliseconds(0)}};
    return o.role == "ping" ? run_ping(node, o) : run_pong(node, o);
  });
}
