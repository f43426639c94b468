#include "offline_run.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <spdlog/spdlog.h>
#include "tt/dynamics/scenario.hpp"

namespace tt::twin_app {

int run_offline(const OfflineOptions& options) {
  dynamics::Scenario scenario;
  try {
    scenario = dynamics::load_scenario(options.scenario);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  std::ofstream file;
  if (options.out) {
    file.open(*options.out);
    if (!file) {
      spdlog::error("--out {}: cannot open for writing", options.out->string());
      return 2;
    }
  }
  std::ostream& out = options.out ? static_cast<std::ostream&>(file) : std::cout;

  std::optional<dynamics::Simulator> sim;
  try {
    sim.emplace(scenario.model, scenario.initial, scenario.commands);
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", options.scenario.string(), e.what());
    return 2;
  }
  spdlog::info("offline: {} actuators, {} s, output every {} s", tt::to_string(scenario.model.actuator.kind),
               scenario.duration, scenario.output_every);

  // Output times are k * output_every (not accumulated sums), plus the end time.
  const auto intervals = static_cast<long>(std::ceil(scenario.duration / scenario.output_every - 1e-9));
  out << dynamics::sample_to_json_line(scenario.model, sim->sample()) << '\n';
  int status = 0;
  for (long k = 1; k <= intervals; ++k) {
    const double t = std::min(scenario.duration, static_cast<double>(k) * scenario.output_every);
    const dynamics::AdvanceResult result = sim->advance_to(t);
    for (const auto& event : result.slack_events) {
      if (event.slack)
        spdlog::warn("t = {:.6f} s: cable {} slack (tension at its minimum)", event.t, event.cable);
      else
        spdlog::info("t = {:.6f} s: cable {} taut again", event.t, event.cable);
    }
    if (!result.ok()) {
      spdlog::error("{}", result.message);
      status = 1;
      break;
    }
    out << dynamics::sample_to_json_line(scenario.model, sim->sample()) << '\n';
  }
  out.flush();
  const dynamics::SolverStatistics stats = sim->statistics();
  spdlog::info("offline: {} steps, {} rhs, {} jacobians ({} rhs for them)", stats.steps, stats.rhs_evaluations,
               stats.jacobian_evaluations, stats.jacobian_rhs_evaluations);
  if (!out) {
    spdlog::error("writing the output failed");
    return 2;
  }
  return status;
}

}  // namespace tt::twin_app
