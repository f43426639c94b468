// What the IK service pays per setpoint (500 Hz budget: 2 ms) and what the periodic search costs once per goal.

#include <benchmark/benchmark.h>

#include "tt/feedforward/feedforward.hpp"
#include "tt/feedforward/periodic.hpp"
#include "tt/ik/setpoint_ik.hpp"

namespace {

using namespace tt::feedforward;
using namespace tt::ik;

void BM_Evaluate(benchmark::State& st) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq31_path();
  const OrientationState s = advance_along(model, OrientationState{}, path, 0.3);
  const PathPoint p = path(s.time);
  for (auto _ : st) benchmark::DoNotOptimize(evaluate(model, s, p));
}
BENCHMARK(BM_Evaluate);

// One 2 ms setpoint interval: quintic segment, RK4 (max_step 0.5 ms -> 4 steps), evaluation at its end.
void BM_StepPerSetpoint(benchmark::State& st) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq31_path();
  OrientationState s{};
  PathPoint from = path(0.0);
  for (auto _ : st) {
    const PathPoint to = path(from.time + 2e-3);
    const StepResult r = step(model, s, from, to);
    benchmark::DoNotOptimize(r);
    s = r.state;
    from = to;
  }
}
BENCHMARK(BM_StepPerSetpoint);

// The hydraulic inversion evaluates three times (the spool-lag term needs the spool rate).
void BM_StepPerSetpointHydraulic(benchmark::State& st) {
  FeedForwardModel model = paper_servo_model();
  model.actuator.kind = tt::ActuatorKind::hydraulic;
  model.actuator.hydraulic.no_load_speed = 1.5;  // the reference valve of PHYSICS.md §5
  model.actuator.hydraulic.feedforward_gain = 1.0 / 1.5;
  const CentroidPath path = paper_eq32_path();
  OrientationState s = consistent_hydraulics(model, OrientationState{}, path(0.0));
  PathPoint from = path(0.0);
  for (auto _ : st) {
    const PathPoint to = path(from.time + 2e-3);
    const StepResult r = step(model, s, from, to);
    benchmark::DoNotOptimize(r);
    s = r.state;
    from = to;
  }
}
BENCHMARK(BM_StepPerSetpointHydraulic);

// All of tt-ik's work per setpoint along eq. 31 (step, static stability check, limit checks, tensions).
void BM_SetpointIk(benchmark::State& st) {
  SetpointIk ik{paper_servo_model(), {.mode = st.range(0) == 0 ? IkMode::dynamic : IkMode::quasi_static}};
  const CentroidPath path = paper_eq31_path();
  std::int64_t k = 0;
  for (auto _ : st) {
    const PathPoint p = path(static_cast<double>(k) * 2e-3);
    const SetpointAnswer a = ik.on_setpoint({.goal_id = "eq31", .stamp_ns = k * 2'000'000, .centroid = p.centroid});
    benchmark::DoNotOptimize(a);
    ++k;
  }
  st.SetLabel(st.range(0) == 0 ? "dynamic" : "quasi-static");
}
BENCHMARK(BM_SetpointIk)->Arg(0)->Arg(1);

void BM_QuasiStaticUnloaded(benchmark::State& st) {
  const FeedForwardModel model = paper_servo_model();
  const PathPoint p = paper_eq31_path()(0.1);
  for (auto _ : st) benchmark::DoNotOptimize(quasi_static(model, p));
}
BENCHMARK(BM_QuasiStaticUnloaded);

void BM_PeriodicSearchEq31(benchmark::State& st) {
  const FeedForwardModel model = paper_servo_model();
  const CentroidPath path = paper_eq31_path();
  for (auto _ : st) benchmark::DoNotOptimize(find_periodic_orientation(model, path, 0.0, 1.0, OrientationState{}));
}
BENCHMARK(BM_PeriodicSearchEq31)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
