// tt-ik: centroid setpoints in, actuator commands out (DESIGN.md §1).

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "ik_node.hpp"
#include "tt/cli/args.hpp"

namespace {

constexpr const char* kUsage = R"(usage: tt-ik [options]

Answers every centroid setpoint on tt/plan/setpoint with an actuator command on tt/ik/command (lengths, length
rates and feed-forward forces for the setpoint's stamp), for the rig that tt/rig/description describes, or with
a rejection on tt/ik/status naming the reason (no command then). Acceptances are reported on tt/ik/status when
the verdict changes, at the start of a goal, and every 0.2 s of stamps. On tt/health it reports STARTING
("waiting for the rig description") until it has a valid rig description, RUNNING from then on; tt-planner
accepts goals only while a tt-ik is RUNNING.

  --mode dynamic|quasi-static  dynamic (default): the orientation follows its own dynamics along the setpoints of
                          a goal and the command compensates the rig's actuator model (servo, rigid, hydraulic);
                          quasi-static: the static equilibrium at each centroid (closed form when unloaded,
                          loaded statics with a payload or gravity)
  --payload KG            mass carried at the centroid besides the description's and each setpoint's (default 0)
  --max-gap S             a longer gap between setpoint stamps restarts the feed-forward at rest (default 0.25)
  --time-base wall|sim    default: $TT_TIME_BASE, else wall
)";

}  // namespace

int main(int argc, char** argv) {
  return tt::dds::run_main("tt-ik", argc, argv, [](tt::dds::MainContext& ctx) {
    tt::cli::Args args(ctx.args);
    if (args.help()) {
      std::printf("%s%s", kUsage, std::string(tt::dds::dds_options_help()).c_str());
      return 0;
    }
    tt::ik::IkOptions options;
    options.core.mode = tt::ik::parse_ik_mode(args.string("--mode", "dynamic"));
    options.payload_mass = args.number("--payload", 0.0);
    if (options.payload_mass < 0.0) throw std::invalid_argument("--payload: must be >= 0");
    options.core.max_gap = args.positive("--max-gap", options.core.max_gap);
    const tt::dds::TimeBase base = tt::dds::time_base_from(args.value("--time-base"));
    args.finish();

    // STARTING on tt/health until a valid rig description arrives: the planner accepts goals only from then on.
    // Health every 0.25 s: the planner takes a tt-ik silent for 1 s as not ready (a killed one's liveliness
    // lapses only after about 3 s).
    tt::dds::Node node{{.name = "tt-ik",
                        .dds = ctx.dds,
                        .time_base = base,
                        .health_period = std::chrono::milliseconds{250},
                        .running_on_run = false}};
    tt::ik::IkNode ik(node, options);
    node.run();
    return 0;
  });
}
