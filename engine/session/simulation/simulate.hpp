#pragma once
// The `bws simulate` session: the virtual walker and its five simulated IMUs
// stepped through the live kinematics pipeline, every hop captured.
//
// Inputs : SimulateOptions (walker, IMU error model, mounting, seed, duration),
//          a Clock (SimClock: as fast as possible; SteadyClock: real time) and
//          the wall-clock start time (only for the folder name and manifest).
// Outputs: a session folder (capture::SessionWriter, fed through the
//          MessageRing and its publisher thread) with, per 100 Hz sample,
//          BWS_IMU (x5), BWS_TRUTH, BWS_FOOT; BWS_JOINTS from calibration on;
//          BWS_GAIT_EVENT / BWS_GAIT_CYCLE as detected; BWS_TREADMILL at 10 Hz;
//          BWS_PROTOCOL at the session's milestones (standing calibration,
//          walking, end); with a lift, the lift/force/treadmill channels,
//          BWS_LIFT_PLAN and BWS_SAFETY (lift_session.hpp). Optionally the IMU stream as the documented CSV that
//          `bws kinematics` reads.
// The pipeline is the one a live session runs: the standing calibration is
// taken from the first stand_s seconds as they arrive, then each sample is
// turned into angles and pushed through the online segmenter.

#include "core/clock.hpp"
#include "session/simulation/lift_session.hpp"
#include "session/simulation/sample_source.hpp"
#include "session/simulation/session_driver.hpp"
#include "core/mounting.hpp"
#include "subject/imu_sim.hpp"
#include "subject/walker.hpp"

#include <array>
#include <ctime>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace bws::session {

struct SimulateOptions {
  subject::WalkerConfig walker;
  subject::ImuErrorModel imu = subject::ImuErrorModel::measurement_default();
  MountingConfig mounting = MountingConfig::paper_default();
  uint64_t seed = 1;
  double duration_s = 60.0;  // whole session, standing window included
  std::string out_dir = "sessions";
  std::string imu_csv;       // if set, also write the IMU stream here (kinematics CSV format)
  bool realtime = false;     // recorded in the manifest; pacing comes from the Clock
  std::string model_path;    // CoM-height LSTM; empty = no estimation hop
  // The lift, its controller and the simulated plant; absent = sensing only.
  // With a lift the session runs at the device's control rate (1 kHz) and the
  // walker and IMUs at rate_hz, which must divide it.
  std::optional<LiftSessionOptions> lift;
  std::string live_lcm_url;  // also publish every message live on this LCM URL ("" = capture only)
  // A protocol (or other driver) steering the session; null = the fixed
  // workflow above. With a driver, duration_s is the maximum and the session
  // ends rest_s after the driver has finished.
  SessionDriver* driver = nullptr;
  double rest_s = 3.0;
  // Where the samples come from; null = the virtual walker and simulated IMUs
  // (walker, imu, mounting above). A recording (bws replay) ends the session
  // when it runs out; walker still gives the body, stand_s, rate_hz and paretic side.
  SampleSource* source = nullptr;
  // Called about once per second of session time (progress bars).
  std::function<void(double t_s)> on_progress;
  // More manifest keys known only at the end (a replay's statistics); called once in finish.
  std::function<nlohmann::json()> manifest_at_end;
  std::string kind = "sim";  // the session folder's kind ("sim", "run")
  bool write_csv = true;     // false: no csv/ folder (capture::SessionOptions::write_csv)
  nlohmann::json manifest_extra = nullptr;  // more manifest keys (protocol, subject, ...)
  // `bws check`: a driver idle past duration_s (a protocol in a
  // bws.wait.seconds that ends after it, or a bws.wait.cycles for more
  // cycles than the time left can hold) ends the session idle_grace_s of
  // session time later, outcome "max_duration", as simulating up to the end
  // would; the grace lets its callbacks run on that much walking, so that
  // one failing on every cycle still fails the check as such.
  // SimulateSummary::idle_cut says where. Off for sessions, which run to the
  // end as recorded.
  bool cut_when_idle_past_end = false;
  double idle_grace_s = 60.0;
};

// Where cut_when_idle_past_end ended a session.
struct IdleCut {
  double at_s = -1.0;    // session time of the cut; -1: not cut
  double seen_s = -1.0;  // when the wait past the end was first seen; -1: none
  double until_s = 0.0;  // the earliest the driver's wait could have ended
  double cycles = 0.0;   // a cycle wait: the cycles it still needed when seen; 0: a time wait
  std::string site;      // "file:line" of the wait
};

struct SimulateSummary {
  std::string session_dir;
  int64_t events_logged = 0;
  std::array<int, 2> cycles{};           // completed cycles per side
  std::array<int, 2> true_cycles{};      // hip peaks of the walker per side
  double hip_flexion_rmse_deg = 0.0;     // pipeline vs truth, both sides, valid samples
  double knee_flexion_rmse_deg = 0.0;
  std::vector<std::string> warnings;     // calibration warnings
  uint64_t overruns = 0;                 // real-time ticks that started late
  // Estimation (when a model was given): the non-paretic side's cycles predict the next cycle.
  int predictions = 0;
  double prediction_rmse_mm = 0.0;       // predicted vs true CoM height over the predicted cycles
  double prediction_max_error_mm = 0.0;
  double handoff_median_ms = 0.0, handoff_max_ms = 0.0;  // submit -> prediction available (wall)
  nlohmann::json lift;                   // LiftSession::summary(), null without a lift
  int64_t ring_dropped = 0;              // messages the capture ring dropped (real time only)
  std::string capture_error;             // non-empty: capture failed (the session held and ended)
  std::string outcome;                   // "completed", "interrupted" (SIGINT/SIGTERM), "max_duration" (driver still running),
                                         // "end_of_recording" (a replayed log ran out while the driver still ran)
  double duration_s = 0.0;               // session time simulated
  IdleCut idle_cut;
};

SimulateSummary run_simulation(const SimulateOptions& options, Clock& clock, std::time_t start_utc);

}  // namespace bws::session
