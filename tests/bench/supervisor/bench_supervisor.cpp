// Cost of Supervisor::tick(): every watchdog evaluated, on a healthy session and
// on one where faults rise, clear and are resumed (transitions pushed and
// drained). Prints figures; never a timed assertion.
//   build-safety/tests/bench/supervisor/bench_supervisor
#include "session/supervisor/supervisor.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace bws;
using namespace bws::supervisor;

SupervisorInputs healthy_inputs(int64_t t_us) {
  SupervisorInputs in;
  in.t_us = t_us;
  in.lift.fresh = in.treadmill.fresh = in.force.fresh = true;
  in.lift.state = in.treadmill.state = devices::DriveState::OperationEnabled;
  return in;
}

void advance(SupervisorInputs& in, int64_t period_us, int64_t k) {
  in.t_us += period_us;
  in.imu_last_sample_us.fill(in.t_us);
  in.script_heartbeat_us = in.t_us;
  in.force.force_n = 300.0 + static_cast<double>(k % 7);
}

void BM_TickHealthy(benchmark::State& state) {
  Supervisor sup{DeviceConfig{}};
  SupervisorInputs in = healthy_inputs(0);
  int64_t k = 0;
  for (auto _ : state) {
    advance(in, 1000, ++k);
    sup.tick(in);
    benchmark::DoNotOptimize(sup.state());
  }
  state.counters["state"] = static_cast<double>(sup.state());
}
BENCHMARK(BM_TickHealthy);

// A 128-tick cycle: an IMU goes stale (degrade), the operator pauses (hold),
// the IMU comes back and the operator resumes (normal). Stop is final, so it
// is not part of the churn.
void BM_TickWithFaultChurn(benchmark::State& state) {
  Supervisor sup{DeviceConfig{}};
  SupervisorInputs in = healthy_inputs(0);
  Transition t;
  int64_t k = 0, transitions = 0;
  for (auto _ : state) {
    advance(in, 1000, ++k);
    const int64_t phase = k % 128;
    if (phase >= 10 && phase < 80) in.imu_last_sample_us[1] = in.t_us - 60'000;  // thigh_r stale
    in.operator_pause = phase == 20;
    in.operator_resume = phase == 100;
    sup.tick(in);
    while (sup.pop_transition(t)) ++transitions;
  }
  state.counters["transitions"] = static_cast<double>(transitions);
  state.counters["dropped"] = static_cast<double>(sup.dropped_transitions());
}
BENCHMARK(BM_TickWithFaultChurn);

}  // namespace

BENCHMARK_MAIN();
