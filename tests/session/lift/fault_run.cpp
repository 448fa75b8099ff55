#include "fault_run.hpp"

#include "bws/imu_sample_t.hpp"
#include "core/clock.hpp"
#include "core/error.hpp"
#include "hardware/sim/sim_rig.hpp"
#include "hardware/simcan/can_rig.hpp"
#include "session/simulation/simulate.hpp"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace bws::test {
namespace {

constexpr std::time_t kStartUtc = 1765540800;  // fixed: the folder name, never the physics

template <typename Message>
Message decode(const lcm::LogEvent& e) {
  Message m;
  if (m.decode(e.data, 0, static_cast<int>(e.datalen)) != e.datalen)
    throw Error("events.lcmlog: a " + e.channel + " message does not decode");
  return m;
}

}  // namespace

int64_t FaultRun::control_period_us() const { return std::llround(1e6 / device.control.rate_hz); }

const safety_state_t* FaultRun::first_escalation() const {
  for (const safety_state_t& s : safety)
    if (s.state != safety_state_t::STATE_NORMAL) return &s;
  return nullptr;
}

int64_t FaultRun::first_predicted_cycle_end_after_fault_us() const {
  for (const gait_cycle_t& c : cycles)
    if (c.side == index(predicted_side) && c.utime > fault_us) return c.utime;
  return -1;
}

double FaultRun::min_measured_force_n(int64_t from_us, int64_t to_us) const {
  double lowest = std::numeric_limits<double>::infinity();
  for (const harness_force_t& f : forces)
    if (f.utime >= from_us && f.utime <= to_us) lowest = std::min(lowest, f.force_n);
  return lowest;
}

int64_t FaultRun::force_constant_since_us(int64_t to_us) const {
  auto last = forces.rend();
  for (auto it = forces.rbegin(); it != forces.rend(); ++it)
    if (it->utime <= to_us) {
      last = it;
      break;
    }
  if (last == forces.rend()) return -1;
  int64_t since = last->utime;
  for (auto it = last; it != forces.rend() && it->force_n == last->force_n; ++it) since = it->utime;
  return since;
}

FaultRun run_fault_session(const FaultRunOptions& o, const std::filesystem::path& out_dir) {
  session::SimulateOptions sim;
  sim.walker.profile = subject::Profile::Hemiplegic;
  sim.walker.paretic_side = Side::Right;
  sim.duration_s = o.duration_s;
  sim.seed = o.seed;
  sim.out_dir = out_dir.string();
  sim.model_path = o.model_path;
  session::LiftSessionOptions lift;
  lift.strategy = o.strategy;
  lift.support_ratio = o.support_ratio;
  // Every tick's force reading in the log: the stuck test needs to see when it froze.
  lift.publish_rate_hz = lift.device.control.rate_hz;
  lift.make_plant = o.can_bus ? session::PlantFactory(simcan::make_can_rig) : session::PlantFactory(sim::make_sim_rig);
  if (!o.fault.empty()) lift.faults.push_back({o.fault_s, o.fault});
  sim.lift = lift;

  SimClock clock;
  const session::SimulateSummary summary = session::run_simulation(sim, clock, kStartUtc);

  FaultRun run;
  run.lift = summary.lift;
  run.device = lift.device;
  run.body_mass_kg = sim.walker.body.mass_kg;
  run.predicted_side = Side::Left;
  run.fault_us = std::llround(o.fault_s * 1e6);
  run.last_imu_sample_us.fill(-1);

  const std::string log_path = summary.session_dir + "/events.lcmlog";
  lcm::LogFile log(log_path, "r");
  if (!log.good()) throw Error(log_path + ": cannot open the session log");
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel == "BWS_SAFETY") {
      run.safety.push_back(decode<safety_state_t>(*e));
    } else if (e->channel == "BWS_GAIT_CYCLE") {
      run.cycles.push_back(decode<gait_cycle_t>(*e));
    } else if (e->channel == "BWS_FORCE") {
      run.forces.push_back(decode<harness_force_t>(*e));
    } else if (e->channel == "BWS_IMU") {
      const imu_sample_t m = decode<imu_sample_t>(*e);
      if (m.utime <= run.fault_us && m.status == 0 && m.sensor_id >= 0 && m.sensor_id < kNumSegments)
        run.last_imu_sample_us[static_cast<size_t>(m.sensor_id)] = m.utime;
    }
  }
  return run;
}

}  // namespace bws::test
