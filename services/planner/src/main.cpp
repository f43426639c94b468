// tt-planner: goals in, time-stamped centroid setpoints out (DESIGN.md §1).

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "planner_node.hpp"
#include "tt/cli/args.hpp"

namespace {

constexpr const char* kUsage = R"(usage: tt-planner [options]

Accepts goals on tt/plan/goal, checks each whole path against the rig's workspace and actuator limits, and
streams centroid setpoints on tt/plan/setpoint at the control rate; reports on tt/plan/goal_status.
A goal that arrives while another executes is rejected (cancel first).

  --rate HZ               control rate (default 500)
  --tracking-bound M      |estimated - commanded centroid| that aborts a goal (default 0.05)
  --rig-timeout S         rig silence that aborts a goal (default 0.5)
  --speed-max M/S         centroid speed of lead-ins and moves without a duration (default 0.25)
  --acceleration-max M/S2 their acceleration (default 1.5)
  --rest-speed M/S        a goal is accepted only while the rig's estimated centroid speed is below this
                          (default 0.02); refused otherwise with reason rig_moving, which tt-mission and
                          ttctl goal --wait-ready send again
  --rest-angular-speed R  and its estimated angular speed below this [rad/s] (default 0.2)
  --stall-timeout S       sim time: abort when the loop stalls this long (default 5)
  --require-ik yes|no     yes (default): accept a goal only while tt-ik reports RUNNING on tt/health (it does
                          once it has the rig description), and abort a goal when tt-ik stops or its liveliness
                          is lost; a goal refused for that says "no IK service ready: ..." and may be sent
                          again (tt-mission does). no: for a loop without tt-ik
  --ik-name NAME          the IK service's Health.process_name (default tt-ik)
  --ik-health-timeout S   a goal is accepted only when the IK service's last tt/health is younger than this
                          (default 2; tt-ik writes one every 0.25 s); a running goal aborts when no tt-ik is
                          alive (stopped, liveliness lost, or silent for 3 times this)
  --time-base wall|sim    default: $TT_TIME_BASE, else wall. In sim time setpoints advance in lockstep with the
                          rig's states.
)";

}  // namespace

int main(int argc, char** argv) {
  return tt::dds::run_main("tt-planner", argc, argv, [](tt::dds::MainContext& ctx) {
    tt::cli::Args args(ctx.args);
    if (args.help()) {
      std::printf("%s%s", kUsage, std::string(tt::dds::dds_options_help()).c_str());
      return 0;
    }
    tt::planner::PlannerOptions options;
    const double rate = args.positive("--rate", 500.0);
    options.runner.control_period_ns = static_cast<std::int64_t>(1e9 / rate);
    options.runner.tracking_bound = args.positive("--tracking-bound", 0.05);
    options.rig_timeout = args.positive("--rig-timeout", 0.5);
    options.stall_timeout = args.positive("--stall-timeout", 5.0);
    options.rest.speed = args.positive("--rest-speed", options.rest.speed);
    options.rest.angular_speed = args.positive("--rest-angular-speed", options.rest.angular_speed);
    const std::string require_ik = args.string("--require-ik", "yes");
    if (require_ik != "yes" && require_ik != "no")
      throw std::invalid_argument("--require-ik: '" + require_ik + "' is neither yes nor no");
    options.require_ik = require_ik == "yes";
    options.ik_process_name = args.string("--ik-name", options.ik_process_name);
    if (options.ik_process_name.empty()) throw std::invalid_argument("--ik-name: must not be empty");
    options.ik_health_timeout = args.positive("--ik-health-timeout", options.ik_health_timeout);
    options.runner.limits.speed_max = args.positive("--speed-max", 0.25);
    options.runner.limits.acceleration_max = args.positive("--acceleration-max", 1.5);
    const tt::dds::TimeBase base = tt::dds::time_base_from(args.value("--time-base"));
    args.finish();

    tt::dds::Node node{{.name = "tt-planner", .dds = ctx.dds, .time_base = base}};
    tt::planner::PlannerNode planner(node, options);
    node.run();
    return 0;
  });
}
