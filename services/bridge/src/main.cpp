// tt-bridge: the hardware bridge (DESIGN.md §1, §4). Talks Modbus/TCP to the rig's hydraulic servo controller
// (or tt-rig-emulator) and publishes the same tt/rig/* topics as tt-twin, with RigDescription.backend hardware.

#include <optional>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <spdlog/logger.h>

#include "bridge_node.hpp"
#include "tt/cli/args.hpp"
#include "tt/cli/realtime.hpp"
#include "tt/core/mechanism_file.hpp"

namespace {

constexpr const char* kUsage = R"(usage: tt-bridge [options]

Lifecycle as ros2_control's: unconfigured (no controller yet, nothing published) -> DISABLED (connected, states
published, commands refused) -> ENABLED (ttctl rig enable: axes enabled, the latest tt/ik/command written each
cycle, clamped to stroke and speed) -> FAULT or ESTOP (axes disabled, the controller holds; only ttctl rig reset
leaves, into DISABLED). Connection loss, a stale controller heartbeat, a controller fault, a frozen transducer,
forces at rest that disagree with the mechanism, or a moving command stream that stops all fault.

  --controller HOST:PORT  the servo controller (default 127.0.0.1:1502)
  --rate HZ               control cycle (default 500)
  --command-timeout S     commands stopping for longer while the last one moved: hold and fault (default 0.2)
  --payload KG            mass at the centroid, for the pose estimate by forward statics (default: the rig
                          file's, else 0)
  --gravity               gravity along -z in the pose estimate
  --mechanism FILE        rig file (default: $TT_MECHANISM_FILE, else the paper's rig); its optional "model"
                          section gives the payload and the cylinders' parameters
  --heartbeat-timeout S   controller heartbeat unchanged this long faults (default 0.05)
  --controller-period S   the controller's cycle period, when its heartbeat counts its cycles (tt-rig-emulator:
                          1/its --rate): each state is stamped at the instant of the cycle that measured it, not
                          at the read that fetched it; 0: at the read (default 0)
  --sensor-stale S        a measured length unchanged to the count this long faults; 0 off (default 0.2)
  --force-mismatch N      at rest, measured forces this far from the mechanism's statics for 0.1 s fault;
                          0 off (default 15)
  --force-mismatch-moving N
                          following a fresh command, measured forces (less the cylinder friction) this far
                          from its feed-forward for 0.1 s fault; 0 off (default 15)
  --following-error M     an enabled axis this far from its target for 0.1 s faults; 0 off (default 0.03)
  --round-trip-max S      every Modbus read slower than this for 0.2 s faults; 0 off (default 0.01)
  --response-timeout S    per Modbus request (default 0.02)
  --misses N              consecutive read timeouts tolerated (cycle skipped) before the link counts as lost
                          (default 2)
  --time-base wall|sim    stamps (default: $TT_TIME_BASE, else wall); the bridge runs in wall time
  --realtime PRIO         run under SCHED_FIFO at PRIO (1..99), as on a rig computer (systemd's
                          CPUSchedulingPolicy=fifo); needs root or CAP_SYS_NICE (refused: a warning)
)";

}  // namespace

int main(int argc, char** argv) {
  return tt::dds::run_main("tt-bridge", argc, argv, [](tt::dds::MainContext& ctx) {
    tt::cli::Args args(ctx.args);
    if (args.help()) {
      std::printf("%s%s", kUsage, std::string(tt::dds::dds_options_help()).c_str());
      return 0;
    }
    tt::bridge::BridgeOptions options;
    const std::string controller = args.string("--controller", "127.0.0.1:1502");
    const auto colon = controller.rfind(':');
    if (colon == std::string::npos || colon == 0) throw std::invalid_argument("--controller: expected HOST:PORT");
    options.host = controller.substr(0, colon);
    char* end = nullptr;
    const long port = std::strtol(controller.c_str() + colon + 1, &end, 10);
    if (*end != '\0' || port < 1 || port > 65535) throw std::invalid_argument("--controller: bad port in '" + controller + "'");
    options.port = static_cast<int>(port);
    options.rate_hz = args.positive("--rate", options.rate_hz);
    options.core.command_timeout = args.positive("--command-timeout", options.core.command_timeout);
    // The rig file first: its optional "model" section (a calibrated rig) gives the payload's default and the
    // cylinders the bridge describes and reads forces through.
    const char* env_mechanism = std::getenv("TT_MECHANISM_FILE");
    std::optional<tt::RigFile> rig;
    if (const auto file = args.value("--mechanism"))
      rig = tt::load_rig_file(*file);
    else if (env_mechanism != nullptr && *env_mechanism != '\0')
      rig = tt::load_rig_file(env_mechanism);
    if (rig) {
      options.core.mechanism = rig->mechanism;
      options.core.payload_mass = rig->model.payload_mass;
      if (rig->model.actuator) options.core.hydraulic = rig->model.actuator->hydraulic;
    }
    options.core.payload_mass = args.number("--payload", options.core.payload_mass);
    if (options.core.payload_mass < 0) throw std::invalid_argument("--payload: must be >= 0");
    options.core.gravity = args.flag("--gravity");
    options.core.heartbeat_timeout = args.positive("--heartbeat-timeout", options.core.heartbeat_timeout);
    options.core.controller_period = args.number("--controller-period", options.core.controller_period);
    if (!(options.core.controller_period >= 0.0) || !std::isfinite(options.core.controller_period))
      throw std::invalid_argument("--controller-period: must be >= 0 (0: stamp at the read)");
    options.core.sensor_stale_time = args.number("--sensor-stale", options.core.sensor_stale_time);
    options.core.force_mismatch_max = args.number("--force-mismatch", options.core.force_mismatch_max);
    auto non_negative = [&args](const std::string& name, double fallback) {
      const double x = args.number(name, fallback);
      if (x < 0) throw std::invalid_argument(name + ": must be >= 0 (0: off)");
      return x;
    };
    options.core.force_mismatch_moving_max =
        non_negative("--force-mismatch-moving", options.core.force_mismatch_moving_max);
    options.core.following_error_max = non_negative("--following-error", options.core.following_error_max);
    options.core.round_trip_max = non_negative("--round-trip-max", options.core.round_trip_max);
    options.response_timeout = args.positive("--response-timeout", options.response_timeout);
    if (options.core.round_trip_max >= options.response_timeout)
      throw std::invalid_argument("--round-trip-max: must be below --response-timeout (a slower reply is a miss)");
    const double misses = args.number("--misses", options.misses_allowed);
    if (misses < 0 || misses > 100 || misses != static_cast<int>(misses))
      throw std::invalid_argument("--misses: must be an integer in 0..100");
    options.misses_allowed = static_cast<int>(misses);
    const tt::dds::TimeBase base = tt::dds::time_base_from(args.value("--time-base"));
    const double realtime = args.number("--realtime", 0);
    if (realtime != 0 && (realtime < 1 || realtime > 99 || realtime != static_cast<int>(realtime)))
      throw std::invalid_argument("--realtime: must be an integer priority in 1..99");
    args.finish();

    if (realtime != 0) tt::cli::set_realtime(static_cast<int>(realtime), *ctx.log, "the bridge");
    tt::dds::Node node{{.name = "tt-bridge", .dds = ctx.dds, .time_base = base}};
    tt::bridge::BridgeNode bridge(node, options);
    node.run();
    return 0;
  });
}
