// Cost per sample of the pose estimator (tt::estimation::update): 2 s of the paper's eq. 31 at 1 Hz on the
// servo twin (tt::dynamics, quasi-static commands of eq. 30, so the platform sways dynamically), sampled at
// 500 Hz with the twin's sensor noise (1e-5 m, 0.5 N), recorded once; each iteration runs the estimator over
// the 1001 samples from a fresh state. Also the quasi-static fallback alone, unloaded (closed form) and with
// gravity (forward statics, Newton). Prints time per sample (items = samples).

#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "tt/core/trajectory.hpp"
#include "tt/dynamics/simulator.hpp"
#include "tt/estimation/pose_estimator.hpp"

using namespace tt;

namespace {

std::vector<estimation::Measurement> recorded_eq31(bool gravity) {
  dynamics::Model model{};
  model.gravity = gravity;
  const double scale = 1.0 + model.mechanism.k / model.actuator.servo.k_a;
  const dynamics::CommandSchedule commands =
      dynamics::ik_command_schedule(model.mechanism, [](double t) { return paper_eq31(t); }, scale);
  dynamics::Simulator sim(model, dynamics::equilibrium_state(model, paper_eq31(0.0).position), commands);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<estimation::Measurement> out;
  for (int k = 0; k <= 1000; ++k) {
    if (k > 0 && !sim.advance_to(0.002 * k).ok()) break;
    const dynamics::Sample s = sim.sample();
    estimation::Measurement m{s.t, s.length, s.length_rate, s.force};
    for (int i = 0; i < 3; ++i) {
      m.length[i] += 1e-5 * unit(rng);
      m.force[i] += 0.5 * unit(rng);
    }
    out.push_back(m);
  }
  return out;
}

void BM_Update(benchmark::State& bench, bool gravity) {
  const std::vector<estimation::Measurement> samples = recorded_eq31(gravity);
  estimation::EstimatorModel model;
  model.gravity = gravity;
  estimation::validate(model);
  int dynamic = 0;
  for (auto _ : bench) {
    estimation::EstimatorState state;
    dynamic = 0;
    for (const estimation::Measurement& m : samples) {
      const estimation::Estimate e = estimation::update(model, state, m);
      dynamic += e.kind == estimation::EstimateKind::dynamic ? 1 : 0;
      benchmark::DoNotOptimize(e);
    }
  }
  bench.SetItemsProcessed(bench.iterations() * static_cast<std::int64_t>(samples.size()));
  bench.counters["per_sample"] = benchmark::Counter(
      static_cast<double>(bench.iterations() * static_cast<std::int64_t>(samples.size())),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  bench.counters["dynamic_share"] = static_cast<double>(dynamic) / static_cast<double>(samples.size());
}

void BM_QuasiStatic(benchmark::State& bench, bool gravity) {
  const std::vector<estimation::Measurement> samples = recorded_eq31(gravity);
  estimation::EstimatorModel model;
  model.gravity = gravity;
  for (auto _ : bench)
    for (const estimation::Measurement& m : samples)
      benchmark::DoNotOptimize(estimation::quasi_static_estimate(model, m.length));
  bench.SetItemsProcessed(bench.iterations() * static_cast<std::int64_t>(samples.size()));
  bench.counters["per_sample"] = benchmark::Counter(
      static_cast<double>(bench.iterations() * static_cast<std::int64_t>(samples.size())),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Update, unloaded, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Update, gravity, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_QuasiStatic, unloaded, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_QuasiStatic, gravity, true)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
