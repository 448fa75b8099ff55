// Throughput of the online path: 5-IMU samples through joint angles and gait
// segmentation on one core (target >= 1,000,000 samples/s).
#include "../kinematics/synthetic.hpp"
#include "kinematics/angles.hpp"
#include "kinematics/segmentation.hpp"

#include <benchmark/benchmark.h>

#include <memory>

namespace {

void BM_AnglesAndSegmentation(benchmark::State& state) {
  bws::kinematics::test::SyntheticGait g;
  g.walk_s = 60;
  g.noise_deg = 0.5;
  const auto frames = g.frames();
  const bws::kinematics::JointAngleEstimator est(bws::kinematics::test::SyntheticGait::identity());
  auto seg = std::make_unique<bws::kinematics::GaitSegmenter>(100.0);
  bws::kinematics::AngleSample s;
  size_t i = 0;
  long events = 0;
  for (auto _ : state) {
    est.compute(frames[i], s);
    seg->push(s);
    events += seg->n_events();
    if (++i == frames.size()) i = 0;  // time keeps going round; the detector copes with the jump
  }
  benchmark::DoNotOptimize(events);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AnglesAndSegmentation);

void BM_AnglesOnly(benchmark::State& state) {
  bws::kinematics::test::SyntheticGait g;
  g.walk_s = 10;
  const auto frames = g.frames();
  const bws::kinematics::JointAngleEstimator est(bws::kinematics::test::SyntheticGait::identity());
  bws::kinematics::AngleSample s;
  size_t i = 0;
  for (auto _ : state) {
    est.compute(frames[i], s);
    benchmark::DoNotOptimize(s);
    if (++i == frames.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AnglesOnly);

}  // namespace

BENCHMARK_MAIN();
