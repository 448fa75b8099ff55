#pragma once
// One simulated lift session with one scheduled fault (run_simulation on the
// SimClock, as fast as possible, against the simulated rig), and what its
// session log says about it: the BWS_SAFETY messages, the gait cycles, and
// the last good IMU sample of each sensor before the fault. The fault tests
// (test_faults.cpp) judge the supervisor's reaction from these, the way an
// analyst would from a recorded session.

#include "bws/gait_cycle_t.hpp"
#include "bws/harness_force_t.hpp"
#include "bws/safety_state_t.hpp"
#include "core/device_config.hpp"
#include "core/types.hpp"
#include "session/simulation/lift_session.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace bws::test {

struct FaultRunOptions {
  std::string fault;          // a fault name (session or plant); empty = no fault
  double fault_s = 8.0;       // when it is injected (walking starts at 3 s)
  double duration_s = 12.0;   // whole session
  session::Strategy strategy = session::Strategy::ConstantBws;
  double support_ratio = 0.4; // r
  std::string model_path;     // CoM-height LSTM; empty = no estimation hop
  uint64_t seed = 1;
  // The simulated world: the rig straight on the plant (hardware/sim), or the
  // drives behind a CAN bus (hardware/simcan, the real master drivers).
  bool can_bus = false;
};

struct FaultRun {
  nlohmann::json lift;                   // LiftSession::summary() (also the manifest's "lift")
  DeviceConfig device;                   // the configuration the session ran with
  double body_mass_kg = 0.0;
  Side predicted_side = Side::Left;      // the non-paretic leg, whose cycles the LSTM predicts from
  int64_t fault_us = 0;
  std::vector<safety_state_t> safety;    // BWS_SAFETY in log order
  std::vector<gait_cycle_t> cycles;      // BWS_GAIT_CYCLE in log order
  std::vector<harness_force_t> forces;   // BWS_FORCE (measured, published every tick) in log order
  // Per sensor, the utime of its last valid BWS_IMU sample at or before the fault (-1: none).
  std::array<int64_t, kNumSegments> last_imu_sample_us{};

  int64_t control_period_us() const;
  // The first BWS_SAFETY message whose state is not normal (the first
  // escalation), or nullptr if the session never left normal.
  const safety_state_t* first_escalation() const;
  // utime of the first cycle end of the predicted leg strictly after the fault, or -1.
  int64_t first_predicted_cycle_end_after_fault_us() const;
  // Lowest measured harness force published in [from_us, to_us] (+inf if none): tells
  // whether a low force came before or after the supervisor's reaction.
  double min_measured_force_n(int64_t from_us, int64_t to_us) const;
  // The start of the run of identical force readings that lasts until to_us:
  // when the value the load cell froze at was first read (-1 if no reading).
  int64_t force_constant_since_us(int64_t to_us) const;
};

// Runs the session in out_dir (a fresh folder is made inside) and reads its log.
FaultRun run_fault_session(const FaultRunOptions& options, const std::filesystem::path& out_dir);

}  // namespace bws::test
