// LSTM figures (docs/estimation.md): inference latency of the 2x120 model
// (fast path and scalar reference in the same run, with their ratio; and the
// fast path with a linear skip path, as the shipped model has),
// training throughput at batch 30 on 2 and 1 threads, inference state bytes,
// and training peak RSS on 6600 synthetic cycles (--rss).
//   ./build-perf/tests/bench/bench_estimation               (benchmarks)
//   ./build-perf/tests/bench/bench_estimation --rss         (6600-cycle epoch, peak RSS)
#include "core/rng.hpp"
#include "estimation/predictor.hpp"
#include "estimation/training.hpp"

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace est = bws::estimation;

namespace {

// with_skip: a linear skip path of random weights (its cost does not depend
// on their values).
est::LstmModel random_model(bool with_skip = false) {
  est::LstmModel m = est::LstmModel::zeros(est::LstmArchitecture{});
  bws::Rng r(1);
  m.init_gaussian(r, 0.1f);
  m.in_mean = {0.52f, 1.1f, 10.0f, 30.0f};
  m.in_sd = {0.02f, 0.45f, 15.0f, 20.0f};
  m.out_mean = {0.53f};
  m.out_sd = {0.01f};
  if (with_skip) {
    const size_t F = est::kSkipFeatures, S = 100;
    m.skip.feature_mean.assign(F, 1.0f);
    m.skip.feature_sd.assign(F, 2.0f);
    for (size_t i = 0; i < F * S; ++i) m.skip.weights.push_back(static_cast<float>(r.normal(0.0, 0.001)));
    m.skip.intercept.assign(S, 0.5f);
  }
  return m;
}

std::vector<float> features() {
  std::vector<float> x(400);
  for (int i = 0; i < 100; ++i) {
    x[static_cast<size_t>(i * 4)] = 0.52f;
    x[static_cast<size_t>(i * 4 + 1)] = 1.0f;
    x[static_cast<size_t>(i * 4 + 2)] = 10 + 25 * std::cos(0.0628f * i);
    x[static_cast<size_t>(i * 4 + 3)] = 30 - 28 * std::cos(0.1257f * i);
  }
  return x;
}

est::Dataset synthetic(int pairs) {
  est::Dataset d;
  bws::Rng r(2);
  for (int k = 0; k < pairs; ++k) {
    est::CyclePair p;
    p.subject = k / 600;
    p.speed_mps = static_cast<float>(0.4 + 0.2 * (k % 8));
    p.height_m = 1.75f;
    p.leg_ratio = 0.52f;
    for (int i = 0; i < 100; ++i) {
      p.hip_flexion_deg[static_cast<size_t>(i)] = static_cast<float>(10 + 25 * std::cos(0.0628 * i) + r.normal(0, 1));
      p.knee_flexion_deg[static_cast<size_t>(i)] = static_cast<float>(30 - 28 * std::cos(0.1257 * i) + r.normal(0, 1));
      p.com_next[static_cast<size_t>(i)] = static_cast<float>(0.51 + 0.01 * p.speed_mps * std::cos(0.1257 * i));
    }
    d.pairs.push_back(p);
  }
  return d;
}

double g_fast_ns = 0, g_ref_ns = 0;

void BM_InferenceFast(benchmark::State& st) {
  est::LstmPredictor p(random_model());
  const auto x = features();
  std::vector<float> y(100);
  for (auto _ : st) {
    p.predict(x.data(), y.data());
    benchmark::DoNotOptimize(y.data());
  }
  st.counters["state_bytes"] = static_cast<double>(p.state_bytes());
  st.counters["weight_bytes"] = static_cast<double>(p.weight_bytes());
}
void BM_InferenceFastWithLinearSkip(benchmark::State& st) {
  est::LstmPredictor p(random_model(true));
  const auto x = features();
  std::vector<float> y(100);
  for (auto _ : st) {
    p.predict(x.data(), y.data());
    benchmark::DoNotOptimize(y.data());
  }
}
void BM_InferenceScalarReference(benchmark::State& st) {
  est::ReferencePredictor p(random_model());
  const auto x = features();
  std::vector<float> y(100);
  for (auto _ : st) {
    p.predict(x.data(), y.data());
    benchmark::DoNotOptimize(y.data());
  }
}
// Throughput: one epoch over 300 pairs at batch 30 (10 optimiser steps).
void BM_Training(benchmark::State& st) {
  const est::Dataset d = synthetic(300);
  std::vector<size_t> idx(d.pairs.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  est::TrainOptions o;
  o.epochs = 1;
  o.batch = 30;
  o.threads = static_cast<int>(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(est::train(d, idx, {}, o).model.params.data());
  st.counters["sequences_per_s"] = benchmark::Counter(double(d.pairs.size()) * double(st.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_InferenceFast)->Repetitions(20)->ReportAggregatesOnly(true)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InferenceFastWithLinearSkip)->Repetitions(20)->ReportAggregatesOnly(true)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InferenceScalarReference)->Repetitions(5)->ReportAggregatesOnly(true)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Training)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

// Median of a simple timed loop, for the printed ratio.
double median_ns(const std::function<void()>& f, int n) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

int rss_run() {
  const est::Dataset d = synthetic(6600);
  const est::Split s = est::split_by_subject(d, 1);
  est::TrainOptions o;
  o.epochs = 1;
  const auto t0 = std::chrono::steady_clock::now();
  est::train(d, s.train, s.validation, o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("6600 cycles (%zu train, %zu validation), 1 epoch 2x120 batch 30, 2 threads: %.1f s, %.0f train seq/s, peak RSS %.1f MB\n",
              s.train.size(), s.validation.size(), secs, double(s.train.size()) / secs, double(ru.ru_maxrss) / 1024.0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--rss") == 0) return rss_run();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  est::LstmPredictor fast(random_model()), fast_skip(random_model(true));
  est::ReferencePredictor ref(random_model());
  const auto x = features();
  std::vector<float> y(100);
  g_fast_ns = median_ns([&] { fast.predict(x.data(), y.data()); }, 2000);
  const double skip_ns = median_ns([&] { fast_skip.predict(x.data(), y.data()); }, 2000);
  g_ref_ns = median_ns([&] { ref.predict(x.data(), y.data()); }, 200);
  std::printf("inference 2x120, 100 steps: fast median %.1f us, scalar reference median %.1f us, ratio %.1fx; state %zu bytes (weights %zu bytes)\n",
              g_fast_ns / 1e3, g_ref_ns / 1e3, g_ref_ns / g_fast_ns, fast.state_bytes(), fast.weight_bytes());
  std::printf("with a linear skip path: fast median %.1f us (+%.1f us); state %zu bytes (weights %zu bytes)\n",
              skip_ns / 1e3, (skip_ns - g_fast_ns) / 1e3, fast_skip.state_bytes(), fast_skip.weight_bytes());
  return 0;
}
