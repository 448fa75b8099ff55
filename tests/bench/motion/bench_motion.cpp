// Per-tick cost of the lift control path at 1 kHz: trajectory sample,
// controller update, safety envelope (tracking, and clipping where the
// bisection runs), the whole tick, and the once-per-cycle prediction push.
// Figures, not assertions (DESIGN.md §3).
#include "motion/bws_controller.hpp"
#include "prediction_fixture.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace bws::motion;
constexpr double kDt = 0.001;

LiftTrajectory make_trajectory() {
  LiftTrajectory tr(trajectory_config(bws::DeviceConfig{}, 10000.0));
  tr.push(test::make_prediction(0, 1.1), 0.0);
  tr.push(test::make_prediction(1, 1.05, 1.75, 0.56), 1.1);
  return tr;
}

void BM_TrajectorySample(benchmark::State& state) {
  LiftTrajectory tr = make_trajectory();
  double t = 0.0, sum = 0.0;
  for (auto _ : state) {
    t += kDt;
    sum += tr.sample(t).z;
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TrajectorySample);

void BM_PredictionPush(benchmark::State& state) {
  LiftTrajectory tr = make_trajectory();
  const auto p = test::make_prediction(2, 1.1);
  double t = 2.2;
  for (auto _ : state) {
    tr.push(p, t);  // check + periodic spline fit
    benchmark::DoNotOptimize(tr.sample(t).z);
    t += 1.1;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PredictionPush);

void BM_ControllerUpdate(benchmark::State& state) {
  const bws::DeviceConfig cfg;
  BwsController ctl(ControllerGains{}, cfg.lift, kDt);
  ctl.reset(MotionState{1.45, 0.0, 0.0}, 0.3);
  ctl.set_mode(LiftMode::Blend);
  ctl.set_beta(0.5);
  LiftEnvelopeResult res;
  res.commanded = MotionState{1.45, 0.0, 0.0};
  ControllerInput in;
  in.force_valid = true;
  in.vcha.valid = true;
  in.vcha.z = 1.45;
  double t = 0.0;
  for (auto _ : state) {
    t += kDt;
    in.t_s = t;
    in.force_n = 220.0 + std::sin(t);
    const auto out = ctl.update(in);
    res.commanded.z = out.desired.position_m;
    ctl.commit(res);
    benchmark::DoNotOptimize(out.desired.position_m);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ControllerUpdate);

// state.range(0): 0 = a feasible sinusoid (no limit acts), 1 = steps beyond the
// range at full speed (speed / braking bisection every tick).
void BM_EnvelopeLift(benchmark::State& state) {
  const bws::DeviceConfig cfg;
  SafetyEnvelope env(cfg, kDt);
  env.reset(MotionState{1.1, 0.0, 0.0});
  const bool clipping = state.range(0) == 1;
  double t = 0.0, sum = 0.0;
  long k = 0;
  for (auto _ : state) {
    t += kDt;
    LiftRequest r;
    if (clipping) {
      r.position_m = (k++ / 1500) % 2 ? 0.0 : 3.0;
    } else {
      const double w = 2.0 * 3.14159265358979323846;
      r = LiftRequest{1.1 + 0.03 * std::sin(w * t), 0.03 * w * std::cos(w * t), -0.03 * w * w * std::sin(w * t)};
    }
    sum += env.lift(r, 300.0, true, true).commanded.z;
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EnvelopeLift)->Arg(0)->Arg(1);

void BM_FullLiftTick(benchmark::State& state) {
  const bws::DeviceConfig cfg;
  LiftTrajectory tr = make_trajectory();
  SafetyEnvelope env(cfg, kDt);
  BwsController ctl(ControllerGains{}, cfg.lift, kDt);
  const MotionState s0{tr.sample(0.0).z + 0.01, 0.0, 0.0};
  env.reset(s0);
  ctl.reset(s0, 0.2);
  ctl.set_mode(LiftMode::Blend);
  ctl.set_beta(0.7);
  bws::lift_command_t msg{};
  double t = 0.0;
  for (auto _ : state) {
    t += kDt;
    ControllerInput in;
    in.t_s = t;
    in.force_n = 10000.0 * (env.lift_state().z - tr.sample(t).z) + 40.0;
    in.force_valid = true;
    in.vcha = tr.sample(t);
    const auto out = ctl.update(in);
    const auto res = env.lift(out.desired, in.force_n, true, true);
    ctl.commit(res);
    ctl.fill(msg, static_cast<int64_t>(t * 1e6), out, res);
    benchmark::DoNotOptimize(msg.position_m);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FullLiftTick);

}  // namespace

BENCHMARK_MAIN();
