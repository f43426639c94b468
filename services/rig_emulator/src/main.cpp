// tt-rig-emulator: a stand-in for the rig's hydraulic servo controller (DESIGN.md §1), serving the register map
// of services/bridge/REGISTER_MAP.md over Modbus/TCP on 127.0.0.1, backed by the twin's hydraulic model in
// real time.

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <spdlog/logger.h>

#include "tt/rig_emulator/controller.hpp"
#include "tt/rig_emulator/server.hpp"
#include "truth_publisher.hpp"
#include "tt/cli/args.hpp"
#include "tt/cli/realtime.hpp"
#include "tt/core/mechanism_file.hpp"
#include "tt/dynamics/model.hpp"
#include "tt/dds/clock.hpp"
#include "tt/dds/node.hpp"
#include "tt/dds/shutdown.hpp"

namespace {

constexpr const char* kUsage = R"(usage: tt-rig-emulator [options]

Emulates the rig's three-axis hydraulic servo controller: a Modbus/TCP server on 127.0.0.1 serving the register
map of services/bridge/REGISTER_MAP.md, backed by the hydraulic twin model stepped in real time. Prints
"listening 127.0.0.1:PORT" on stdout once it accepts connections.

  --port N            TCP port (default 1502; 0: any free port)
  --rate HZ           controller cycle rate (default 1000)
  --mechanism FILE    rig file (default: $TT_MECHANISM_FILE, else the paper's rig); its optional "model"
                      section sets per-spring stiffness, payload and the hydraulic parameters
  --start X,Y,Z       the platform starts at rest in equilibrium at this centroid [m] (default 0,0,0.5)
  --payload KG        mass carried at the centroid (default: the rig file's, else 0)
  --gravity           gravity along -z
  --following-error M controller following-error bound [m] (default 0.02, for 0.05 s)
  --fault SPEC        inject a fault (repeatable); SPEC is one of
                        refuse@T[+D]  drop@T  latency:MS@T[+D]  freeze:AXIS@T  stick:AXIS@T
                        break:SPRING@T  hang@T  corrupt:AXIS@T  weaken:SPRING:LOSS@T  payload:KG@T
                        leak:AXIS:RATE@T  drift:AXIS:RATE@T   (T, D: seconds since start; AXIS, SPRING: 0..2;
                        LOSS a fraction; leak RATE in m^3/(s Pa) per s; drift RATE in m/s, may be < 0)
  --faults FILE       faults from a file, one SPEC per line, '#' comments
  --realtime PRIO     run the controller cycle and the Modbus server under SCHED_FIFO at PRIO (1..99), as a
                      real servo controller's firmware runs on its own CPU; needs root or CAP_SYS_NICE (refused:
                      a warning, and the emulator runs at normal priority)
  --truth-rate HZ     publish the emulated plant's true state as tt::TwinTruth on tt/twin/truth at this rate
                      (default 500; 0: off), stamped on the wall clock, header.writer_id
                      'tt-rig-emulator (test rig truth)'. A TEST RIG'S TRUTH, for scoring the hardware path
                      (tt-mission, the tests) as the twin path is scored: a real controller has none, and no
                      control-path process reads it. The DDS options below choose the domain and profile.
)";

tt::Vec3 parse_vec3(const std::string& name, const std::string& text) {
  std::istringstream in(text);
  tt::Vec3 v;
  char c1 = 0;
  char c2 = 0;
  if (!(in >> v[0] >> c1 >> v[1] >> c2 >> v[2]) || c1 != ',' || c2 != ',' || !in.eof() || !v.allFinite())
    throw std::invalid_argument(name + ": '" + text + "' is not X,Y,Z");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  return tt::dds::run_main("tt-rig-emulator", argc, argv, [](tt::dds::MainContext& ctx) {
    tt::cli::Args args(ctx.args);
    if (args.help()) {
      std::printf("%s%s", kUsage, std::string(tt::dds::dds_options_help()).c_str());
      return 0;
    }
    tt::rig_emulator::ServerOptions server;
    const double port = args.number("--port", 1502);
    if (port < 0 || port > 65535 || port != static_cast<int>(port) || (port > 0 && port < 1024))
      throw std::invalid_argument("--port: must be 0 or an integer in 1024..65535");
    server.port = static_cast<int>(port);
    server.cycle_period = 1.0 / args.positive("--rate", 1000.0);
    tt::rig_emulator::ControllerOptions controller;
    const char* env_mechanism = std::getenv("TT_MECHANISM_FILE");
    // The rig file's optional "model" section (a test rig off the nominal, a calibrated rig): per-spring
    // stiffness, payload and the hydraulic parameters; the plant stays hydraulic whatever kind it names.
    if (const auto file = args.value("--mechanism"))
      tt::dynamics::apply(tt::load_rig_file(*file), controller.model);
    else if (env_mechanism != nullptr && *env_mechanism != '\0')
      tt::dynamics::apply(tt::load_rig_file(env_mechanism), controller.model);
    controller.model.actuator.kind = tt::ActuatorKind::hydraulic;
    controller.model.payload_mass = args.number("--payload", controller.model.payload_mass);
    if (controller.model.payload_mass < 0.0) throw std::invalid_argument("--payload: must be >= 0");
    controller.model.gravity = args.flag("--gravity");
    controller.r_start_world = parse_vec3("--start", args.string("--start", "0,0,0.5"));
    controller.following_error_max = args.positive("--following-error", controller.following_error_max);
    while (const auto spec = args.value("--fault")) server.faults.push_back(tt::rig_emulator::parse_fault(*spec));
    while (const auto file = args.value("--faults"))
      for (auto& f : tt::rig_emulator::load_faults(*file)) server.faults.push_back(std::move(f));
    const double realtime = args.number("--realtime", 0);
    if (realtime != 0 && (realtime < 1 || realtime > 99 || realtime != static_cast<int>(realtime)))
      throw std::invalid_argument("--realtime: must be an integer priority in 1..99");
    const double truth_rate = args.number("--truth-rate", 500.0);
    if (!(truth_rate >= 0) || !std::isfinite(truth_rate))
      throw std::invalid_argument("--truth-rate: must be >= 0 (0: off)");
    args.finish();

    if (realtime != 0) tt::cli::set_realtime(static_cast<int>(realtime), *ctx.log, "controller cycle and Modbus server");
    tt::rig_emulator::Controller emulated(controller);
    for (const auto& f : server.faults) ctx.log->info("scheduled fault: {}", f.text);
    std::unique_ptr<tt::rig_emulator::TruthPublisher> truth;
    if (truth_rate > 0) {
      truth = std::make_unique<tt::rig_emulator::TruthPublisher>(ctx.dds, controller.model);
      // The step's instant on the steady clock, as a wall-clock stamp (the run's time base for the hardware path).
      const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(1e9 / truth_rate)));
      server.on_step = [&truth, period, next = std::chrono::steady_clock::time_point{}](
                           std::chrono::steady_clock::time_point at, const tt::dynamics::Sample& sample) mutable {
        if (at < next) return;
        next = at + period;
        const std::int64_t steady_ns =
            std::chrono::duration_cast<std::chrono::nanoseconds>(at.time_since_epoch()).count();
        truth->push(tt::dds::wall_ns_of_steady(steady_ns), sample);
      };
      ctx.log->info("publishing the emulated plant's true state on tt/twin/truth at {} Hz as '{}' (domain {}): a "
                    "test rig's truth for scoring, never read by the control path",
                    truth_rate, tt::rig_emulator::kTruthWriterId, ctx.dds.domain_id);
    }
    std::atomic<bool> stop{false};
    const std::size_t id = tt::dds::ShutdownSignal::instance().add([&stop] { stop = true; });
    tt::rig_emulator::serve(emulated, server, stop);
    tt::dds::ShutdownSignal::instance().remove(id);
    if (truth && truth->dropped() > 0) ctx.log->warn("{} truth samples dropped (the writer fell behind)", truth->dropped());
    ctx.log->info("stopped");
    return 0;
  });
}
