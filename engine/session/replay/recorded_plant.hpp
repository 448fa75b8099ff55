#pragma once
// RecordedPlant: the lift, load cell and treadmill of a recorded session, as
// devices that report what the recording says they reported (`bws replay`
// without --resimulate).
//
// Inputs : RecordedLog's BWS_LIFT_STATE, BWS_FORCE and BWS_TREADMILL.
// Outputs: devices::LiftDrive / LoadCell / TreadmillDrive whose read() gives
//          the latest recorded reading at or before the replay's clock
//          (fresh only when a new one arrived since the previous read, so the
//          supervisor's staleness watchdogs see the recorded rate), and whose
//          write() goes nowhere: replay recomputes the commands the engine
//          would send, the recording decides what the devices did. Drive state,
//          statusword, EMCY code and homing come from the recording too, so a
//          recorded drive fault trips the replayed supervisor as it did live.
// Truth  : none; the true_* accessors return NaN (nothing to score against).
// Faults : none can be injected into a recording (inject() throws).

#include "session/replay/recorded_log.hpp"
#include "session/simulation/plant_link.hpp"

#include <memory>

namespace bws::replay {

class RecordedPlant final : public session::PlantLink {
 public:
  explicit RecordedPlant(RecordedLog& log);
  ~RecordedPlant() override;

  void on_walker_sample(double, double) override {}
  void advance(double dt_s) override;
  double true_harness_force_n() const override;
  double true_pelvis_height_m() const override;
  double true_lift_position_m() const override;
  void inject(const std::string& fault) override;
  std::vector<std::string> fault_names() const override { return {}; }

  devices::LiftDrive& lift() override;
  devices::LoadCell& load_cell() override;
  devices::TreadmillDrive& treadmill() override;

  class Lift;
  class Force;
  class Belt;

 private:
  RecordedLog& log_;
  int64_t now_us_ = 0;
  std::unique_ptr<Lift> lift_;
  std::unique_ptr<Force> force_;
  std::unique_ptr<Belt> belt_;
};

// A PlantFactory for LiftSessionOptions::make_plant that hands out one
// RecordedPlant on `log` (the log must outlive the session).
session::PlantFactory recorded_plant_factory(RecordedLog& log);

}  // namespace bws::replay
