// Core micro-benchmarks. Run: build/tests/bench/bench_core --benchmark_min_time=0.05
#include "adit/core/adaptive_planner.hpp"
#include "adit/core/checksum.hpp"
#include "adit/core/frechet.hpp"
#include "adit/core/nearest_point.hpp"
#include "adit/core/view_plan.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

namespace {

using adit::core::Vec3;

// A 20 MB map's checksum, the cost paid on every transfer and store.
void BM_Checksum20MB(benchmark::State& state) {
  std::vector<std::uint8_t> blob(20u << 20u, 0x5a);
  for (auto _ : state) benchmark::DoNotOptimize(adit::core::checksum64(blob));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(blob.size()));
}
BENCHMARK(BM_Checksum20MB)->Unit(benchmark::kMillisecond);

// Baseline: copying the same 20 MB.
void BM_Memcpy20MB(benchmark::State& state) {
  std::vector<std::uint8_t> blob(20u << 20u, 0x5a);
  std::vector<std::uint8_t> out(blob.size());
  for (auto _ : state) {
    std::memcpy(out.data(), blob.data(), blob.size());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(blob.size()));
}
BENCHMARK(BM_Memcpy20MB)->Unit(benchmark::kMillisecond);

// 65,536 points: a 20 m x 4 m wall at y = 1.5 (256 x 192) and 4 m of floor before it (256 x 64).
std::vector<Vec3> receding_wall_cloud() {
  std::vector<Vec3> pts;
  pts.reserve(65536);
  for (int i = 0; i < 256; ++i) {
    const double x = -2.0 + 20.0 * i / 255.0;
    for (int k = 0; k < 192; ++k) pts.emplace_back(x, 1.5, 4.0 * k / 191.0);
    for (int k = 1; k <= 64; ++k) pts.emplace_back(x, 1.5 - 4.0 * k / 64.0, 0.0);
  }
  return pts;
}

// One adaptive tick (N = 8) of a quadruped in front of a wall that receded 1.5 m since the
// tour was planned: 8 filtered nearest-point queries, Frechet, yaw-only alignment.
template <typename Cloud>
void BM_AdaptiveTick(benchmark::State& state) {
  const Cloud cloud(receding_wall_cloud());
  const adit::core::CameraModel camera;
  const double s_u = camera.footprint_width(2.0) * (1.0 - camera.gamma_h());
  adit::core::PoseSequence tour;
  // Mid-wall (x from 2 m), so that the floor around the robot is there in full.
  for (int k = 0; k < 14; ++k) {
    tour.push_back({Vec3(2.0 + k * s_u, -2.0, 1.0), std::numbers::pi / 2});
  }
  adit::core::AdaptivePlanner planner(tour, camera, adit::core::PlatformLimits::quadruped(),
                                      Vec3(0, 1, 0));
  const adit::core::ViewPose robot = tour.front();
  for (auto _ : state) benchmark::DoNotOptimize(planner.tick(robot, 0.0, cloud));
  state.counters["cloud_points"] = static_cast<double>(cloud.size());
}
BENCHMARK_TEMPLATE(BM_AdaptiveTick, adit::core::KdTreeCloud)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);
// Baseline: the same tick with the linear-scan nearest-point query.
BENCHMARK_TEMPLATE(BM_AdaptiveTick, adit::core::BruteForceCloud)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

// Global view plan of a 20 m x 5 m wall with the paper's camera.
void BM_GlobalViewPlan20x5(benchmark::State& state) {
  const adit::core::Polygon roi({{0, 0, 0}, {20, 0, 0}, {20, 0, 5}, {0, 0, 5}});
  const adit::core::CameraModel camera;
  const auto platform = adit::core::PlatformLimits::aerial();
  std::size_t views = 0;
  for (auto _ : state) {
    const auto plan = adit::core::plan_global_views(roi, camera, platform);
    views = plan.views.size();
    benchmark::DoNotOptimize(plan);
  }
  state.counters["views"] = static_cast<double>(views);
}
BENCHMARK(BM_GlobalViewPlan20x5)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

// Discrete Frechet distance of two random 1000-point curves.
void BM_Frechet1000x1000(benchmark::State& state) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  adit::core::Path p(1000);
  adit::core::Path q(1000);
  for (auto& x : p) x = Vec3(u(rng), u(rng), u(rng));
  for (auto& x : q) x = Vec3(u(rng), u(rng), u(rng));
  for (auto _ : state) benchmark::DoNotOptimize(adit::core::discrete_frechet(p, q));
}
BENCHMARK(BM_Frechet1000x1000)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
