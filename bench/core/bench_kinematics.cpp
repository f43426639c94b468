// Per-call cost of the kinematics core: closed-form IK and FK, loaded inverse and forward statics.
// Targets on the project machine: closed forms <= 100 ns, loaded statics <= 20 us. Run a Release build:
//   build/bin/bench_kinematics

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "tt/core/kinematics.hpp"
#include "tt/core/statics.hpp"
#include "tt/core/workspace.hpp"

namespace {

using tt::Vec3;

// A fixed set of centroids in the working volume, cycled through so that no call is a repeat of the last.
const std::vector<Vec3>& centroids() {
  static const std::vector<Vec3> out = [] {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Vec3> v;
    for (int i = 0; i < 256; ++i) v.emplace_back(0.2 * u(rng), 0.2 * u(rng), 0.5 + 0.2 * u(rng));
    return v;
  }();
  return out;
}

std::vector<Vec3> lengths_of(const std::vector<Vec3>& rs) {
  std::vector<Vec3> out;
  const tt::Mechanism m = tt::paper_mechanism();
  for (const Vec3& r : rs) out.push_back(tt::inverse_kinematics(m, r).length);
  return out;
}

const tt::Wrench kGravity2kg{Vec3(0, 0, -2.0 * 9.81), Vec3::Zero()};
const tt::Wrench kOblique{Vec3(10.0, 15.0, -30.0), Vec3(0.2, -0.1, 0.5)};

void BM_InverseKinematicsClosedForm(benchmark::State& state) {
  const tt::Mechanism m = tt::paper_mechanism();
  const auto& rs = centroids();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tt::inverse_kinematics(m, rs[i++ & 255]));
  }
}
BENCHMARK(BM_InverseKinematicsClosedForm);

void BM_ForwardKinematicsTrilateration(benchmark::State& state) {
  const tt::Mechanism m = tt::paper_mechanism();
  const auto ls = lengths_of(centroids());
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tt::forward_kinematics(m, ls[i++ & 255]));
  }
}
BENCHMARK(BM_ForwardKinematicsTrilateration);

void BM_InverseStatics(benchmark::State& state, const tt::Wrench& load) {
  const tt::Mechanism m = tt::paper_mechanism();
  const auto& rs = centroids();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tt::inverse_statics(m, rs[i++ & 255], load));
  }
}
BENCHMARK_CAPTURE(BM_InverseStatics, gravity_2kg, kGravity2kg)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_InverseStatics, oblique_force_and_moment, kOblique)->Unit(benchmark::kMicrosecond);

void BM_ForwardStatics(benchmark::State& state, const tt::Wrench& load) {
  const tt::Mechanism m = tt::paper_mechanism();
  const auto ls = lengths_of(centroids());
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tt::forward_statics(m, ls[i++ & 255], load));
  }
}
BENCHMARK_CAPTURE(BM_ForwardStatics, gravity_2kg, kGravity2kg)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ForwardStatics, oblique_force_and_moment, kOblique)->Unit(benchmark::kMicrosecond);

void BM_WorkspaceCheckUnloaded(benchmark::State& state) {
  const tt::Mechanism m = tt::paper_mechanism();
  const auto& rs = centroids();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tt::check_workspace(m, rs[i++ & 255]));
  }
}
BENCHMARK(BM_WorkspaceCheckUnloaded)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
