// What the hardware path costs on this machine: the Modbus/TCP round trip to the (emulated) servo controller,
// the highest cycle rate the bridge's cycle sustains (read, BridgeCore, write; no DDS), and the jitter of that
// cycle at 500 Hz on the steady clock. The emulator runs in this process (its own threads, 1 kHz model) on
// 127.0.0.1:15039. Figures are printed as counters (microseconds); never run by ctest.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "tt/bridge/bridge_core.hpp"
#include "tt/rig_emulator/controller.hpp"
#include "tt/bridge/modbus_client.hpp"
#include "tt/rig_emulator/server.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kPort = 15039;

/// One emulator for the whole run.
class Emulator {
 public:
  Emulator() : controller_(options()) {
    thread_ = std::thread([this] {
      tt::rig_emulator::ServerOptions server;
      server.port = kPort;
      tt::rig_emulator::serve(controller_, server, stop_);
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  ~Emulator() {
    stop_ = true;
    thread_.join();
  }

 private:
  static tt::rig_emulator::ControllerOptions options() {
    tt::rig_emulator::ControllerOptions o;
    o.model.actuator.kind = tt::ActuatorKind::hydraulic;
    return o;
  }
  tt::rig_emulator::Controller controller_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

Emulator& emulator() {
  static Emulator e;
  return e;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

double us_since(Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); }

void connect(tt::bridge::ModbusClient& client) {
  std::string error;
  if (!client.connect(error)) throw std::runtime_error(error);
}

// FC 04 of the 64 input registers plus FC 16 of the 40 holding registers: one bridge cycle's traffic.
void BM_ModbusRoundTrip(benchmark::State& st) {
  emulator();
  tt::bridge::ModbusClient client("127.0.0.1", kPort, 0.1);
  connect(client);
  tt::bridge::BridgeCore core(tt::bridge::BridgeConfig{});
  const auto image = *core.cycle(0, 0, client.read_status(core.range())).write;
  std::vector<double> read_us;
  std::vector<double> cycle_us;
  for (auto _ : st) {
    const auto t0 = Clock::now();
    const auto status = client.read_status(core.range());
    read_us.push_back(us_since(t0));
    std::string error;
    if (!status.ok() || !client.write_command(image, error)) {
      st.SkipWithError("modbus failure");
      break;
    }
    cycle_us.push_back(us_since(t0));
  }
  st.counters["read_p50_us"] = percentile(read_us, 0.5);
  st.counters["read_p99_us"] = percentile(read_us, 0.99);
  st.counters["read_write_p50_us"] = percentile(cycle_us, 0.5);
  st.counters["read_write_p99_us"] = percentile(cycle_us, 0.99);
}
BENCHMARK(BM_ModbusRoundTrip)->Iterations(5000)->UseRealTime();

// The bridge's cycle as fast as it goes: read, BridgeCore::cycle (decode, supervision, FK pose, safety),
// write. Its inverse is the highest sustainable cycle rate (DDS publication not included; it is asynchronous).
void BM_BridgeCycleFlatOut(benchmark::State& st) {
  emulator();
  tt::bridge::ModbusClient client("127.0.0.1", kPort, 0.1);
  connect(client);
  tt::bridge::BridgeConfig config;
  config.gravity = st.range(0) != 0;  // forward statics instead of the closed form
  config.heartbeat_timeout = 1.0;
  config.sensor_stale_time = 0.0;
  tt::bridge::BridgeCore core(config);
  for (auto _ : st) {
    const std::int64_t now = Clock::now().time_since_epoch().count();
    const auto out = core.cycle(now, now, client.read_status(core.range()));
    std::string error;
    if (!out.write || !client.write_command(*out.write, error)) {
      st.SkipWithError("modbus failure");
      break;
    }
  }
  st.counters["cycles_per_s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BridgeCycleFlatOut)->Arg(0)->Arg(1)->ArgName("gravity")->Iterations(5000)->UseRealTime();

// 500 Hz on the steady clock for 4 s, as tt-bridge's WaitLoop runs it: lateness of each cycle's start against
// its slot, and the cycle's duration.
void BM_BridgeCycleJitterAt500Hz(benchmark::State& st) {
  emulator();
  tt::bridge::ModbusClient client("127.0.0.1", kPort, 0.1);
  connect(client);
  tt::bridge::BridgeCore core(tt::bridge::BridgeConfig{});
  std::vector<double> late_us;
  std::vector<double> duration_us;
  long overruns = 0;
  for (auto _ : st) {
    const auto start = Clock::now();
    for (int k = 1; k <= 2000; ++k) {
      const auto slot = start + std::chrono::microseconds(2000 * k);
      std::this_thread::sleep_until(slot);
      const auto t0 = Clock::now();
      late_us.push_back(std::chrono::duration<double, std::micro>(t0 - slot).count());
      const std::int64_t now = t0.time_since_epoch().count();
      const auto out = core.cycle(now, now, client.read_status(core.range()));
      std::string error;
      if (out.write) (void)client.write_command(*out.write, error);
      duration_us.push_back(us_since(t0));
      if (Clock::now() > slot + std::chrono::microseconds(2000)) ++overruns;
    }
  }
  st.counters["late_p50_us"] = percentile(late_us, 0.5);
  st.counters["late_p99_us"] = percentile(late_us, 0.99);
  st.counters["late_max_us"] = percentile(late_us, 1.0);
  st.counters["cycle_p50_us"] = percentile(duration_us, 0.5);
  st.counters["cycle_p99_us"] = percentile(duration_us, 0.99);
  st.counters["overruns"] = static_cast<double>(overruns);
}
BENCHMARK(BM_BridgeCycleJitterAt500Hz)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
