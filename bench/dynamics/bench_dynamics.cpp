// Real-time factor of the twin: 10 s of the paper's eq. 31 (1 Hz circle) with output every 1 ms (advance_to
// at 1 kHz), single thread, for the servo and the hydraulic model: with the model's default tolerances, with
// tight ones (rtol 1e-8), and stepped as the DDS twin does (set_command + advance_to per 1 ms interval, where
// the integrator must stop at every step because the next command is not known yet). Counters per
// simulated second: integrator steps, right-hand-side evaluations (integrator proper), Jacobians and the
// right-hand sides their difference quotients cost. `jac_rhs_share` is the fraction of all right-hand sides
// spent on Jacobians: an analytic Jacobian could save at most that fraction of the RHS work.

#include <benchmark/benchmark.h>
#include "tt/core/trajectory.hpp"
#include "tt/dynamics/simulator.hpp"

using namespace tt;
using namespace tt::dynamics;

namespace {

enum class Stepping { schedule, set_command };

// rtol 0: the model's default tolerances.
void run_eq31(benchmark::State& bench, ActuatorKind kind, double rtol, Stepping stepping = Stepping::schedule) {
  Model model{};
  model.actuator.kind = kind;
  if (rtol > 0.0) {
    model.integrator.relative_tolerance = rtol;
    model.integrator.absolute_tolerance_position = rtol * 1e-3;  // as the defaults: rtol 1e-7, 1e-10 m, 1e-8 m/s
    model.integrator.absolute_tolerance_velocity = rtol * 1e-1;
  }
  const double scale = kind == ActuatorKind::servo ? 1.0 + model.mechanism.k / model.actuator.servo.k_a : 1.0;
  const CommandSchedule commands = ik_command_schedule(model.mechanism, [](double t) { return paper_eq31(t); }, scale);
  const State start = equilibrium_state(model, paper_eq31(0.0).position);
  const double duration = 10.0;
  const int outputs = 10000;
  SolverStatistics stats{};
  double simulated = 0.0;
  for (auto _ : bench) {
    Simulator sim(model, start, commands);
    for (int n = 1; n <= outputs; ++n) {
      const double t = duration * n / outputs;
      if (stepping == Stepping::set_command) {
        // The DDS twin's loop: the command for the next interval (length and rate), then advance.
        const CommandSample c = commands.at(sim.state().t);
        sim.set_command(c.length, (commands.at(t).length - c.length) / (t - sim.state().t));
      }
      const AdvanceResult r = sim.advance_to(t);
      if (!r.ok()) {
        bench.SkipWithError(r.message.c_str());
        return;
      }
      benchmark::DoNotOptimize(sim.state().r_world.data());
    }
    const SolverStatistics s = sim.statistics();
    stats.steps += s.steps;
    stats.rhs_evaluations += s.rhs_evaluations;
    stats.jacobian_evaluations += s.jacobian_evaluations;
    stats.jacobian_rhs_evaluations += s.jacobian_rhs_evaluations;
    stats.reinitialisations += s.reinitialisations;
    stats.error_test_failures += s.error_test_failures;
    simulated += duration;
  }
  bench.counters["real_time_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  bench.counters["reinit_per_sim_s"] = static_cast<double>(stats.reinitialisations) / simulated;
  bench.counters["err_fail_per_sim_s"] = static_cast<double>(stats.error_test_failures) / simulated;
  bench.counters["steps_per_sim_s"] = static_cast<double>(stats.steps) / simulated;
  bench.counters["rhs_per_sim_s"] = static_cast<double>(stats.rhs_evaluations) / simulated;
  bench.counters["jac_per_sim_s"] = static_cast<double>(stats.jacobian_evaluations) / simulated;
  bench.counters["jac_rhs_per_sim_s"] = static_cast<double>(stats.jacobian_rhs_evaluations) / simulated;
  bench.counters["jac_rhs_share"] = static_cast<double>(stats.jacobian_rhs_evaluations) /
                                    static_cast<double>(stats.rhs_evaluations + stats.jacobian_rhs_evaluations);
}

void BM_Eq31Servo(benchmark::State& s) { run_eq31(s, ActuatorKind::servo, 0.0); }
void BM_Eq31Hydraulic(benchmark::State& s) { run_eq31(s, ActuatorKind::hydraulic, 0.0); }
void BM_Eq31Rigid(benchmark::State& s) { run_eq31(s, ActuatorKind::rigid, 0.0); }
void BM_Eq31ServoTight(benchmark::State& s) { run_eq31(s, ActuatorKind::servo, 1e-8); }
void BM_Eq31ServoLoose(benchmark::State& s) { run_eq31(s, ActuatorKind::servo, 1e-6); }
void BM_Eq31HydraulicLoose(benchmark::State& s) { run_eq31(s, ActuatorKind::hydraulic, 1e-6); }
void BM_Eq31HydraulicTight(benchmark::State& s) { run_eq31(s, ActuatorKind::hydraulic, 1e-8); }
void BM_Eq31ServoSetCommand(benchmark::State& s) { run_eq31(s, ActuatorKind::servo, 0.0, Stepping::set_command); }
void BM_Eq31HydraulicSetCommand(benchmark::State& s) {
  run_eq31(s, ActuatorKind::hydraulic, 0.0, Stepping::set_command);
}

}  // namespace

BENCHMARK(BM_Eq31Servo)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Eq31Hydraulic)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Eq31Rigid)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Eq31ServoTight)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Eq31HydraulicTight)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Eq31ServoLoose)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Eq31HydraulicLoose)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Eq31ServoSetCommand)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Eq31HydraulicSetCommand)->Unit(benchmark::kMillisecond)->MinTime(2.0);

BENCHMARK_MAIN();
