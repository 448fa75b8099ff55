#include "session/replay/recorded_plant.hpp"

#include "core/clock.hpp"
#include "core/error.hpp"

#include <cmath>
#include <limits>

namespace bws::replay {
namespace {

// Device lifecycle of a recording: configure/activate always succeed (the
// recorded devices were up), deactivate is the end of the replay.
class RecordedLifecycle {
 public:
  devices::Lifecycle lifecycle() const { return state_; }
  void configure() { state_ = devices::Lifecycle::Configured; }
  void activate() { state_ = devices::Lifecycle::Active; }
  void deactivate() { state_ = devices::Lifecycle::Configured; }

 private:
  devices::Lifecycle state_ = devices::Lifecycle::Unconfigured;
};

// Pops every queued message due at or before now; true if there was one, the last in `latest`.
template <class Msg>
bool pop_due(std::deque<Msg>& q, int64_t now_us, Msg& latest) {
  bool any = false;
  while (!q.empty() && q.front().utime <= now_us) {
    latest = q.front();
    q.pop_front();
    any = true;
  }
  return any;
}

}  // namespace

class RecordedPlant::Lift final : public devices::LiftDrive {
 public:
  Lift(RecordedLog& log, const int64_t& now) : log_(log), now_(now) {}
  std::string name() const override { return "recorded lift"; }
  devices::Lifecycle lifecycle() const override { return life_.lifecycle(); }
  void configure() override { life_.configure(); }
  void activate() override { life_.activate(); }
  void deactivate() override { life_.deactivate(); }
  devices::LiftFeedback read() override {
    devices::LiftFeedback fb;
    fb.fresh = pop_due(log_.lift_state, now_, last_);
    fb.t_us = last_.utime;
    fb.position_m = last_.position_m;
    fb.velocity_mps = last_.velocity_mps;
    fb.state = static_cast<devices::DriveState>(last_.drive_state);
    fb.statusword = static_cast<uint16_t>(last_.statusword);
    fb.error_code = static_cast<uint16_t>(last_.error_code);
    fb.homed = last_.homed;
    return fb;
  }
  void write(const devices::LiftSetpoint&) override {}
  void quick_stop() override {}
  void fault_reset() override {}

 private:
  RecordedLog& log_;
  const int64_t& now_;
  RecordedLifecycle life_;
  lift_state_t last_{};
};

class RecordedPlant::Force final : public devices::LoadCell {
 public:
  Force(RecordedLog& log, const int64_t& now) : log_(log), now_(now) {}
  std::string name() const override { return "recorded load cell"; }
  devices::Lifecycle lifecycle() const override { return life_.lifecycle(); }
  void configure() override { life_.configure(); }
  void activate() override { life_.activate(); }
  void deactivate() override { life_.deactivate(); }
  devices::ForceReading read() override {
    devices::ForceReading r;
    r.fresh = pop_due(log_.force, now_, last_);
    r.t_us = last_.utime;
    r.force_n = last_.force_n;
    r.raw_counts = last_.raw_counts;
    r.status = last_.status;
    return r;
  }

 private:
  RecordedLog& log_;
  const int64_t& now_;
  RecordedLifecycle life_;
  harness_force_t last_{};
};

// The belt shares BWS_TREADMILL with LogSampleSource (the commanded speed for
// the pipeline); both read it as a level (RecordedLog::latest_due).
class RecordedPlant::Belt final : public devices::TreadmillDrive {
 public:
  Belt(RecordedLog& log, const int64_t& now) : log_(log), now_(now) {}
  std::string name() const override { return "recorded treadmill"; }
  devices::Lifecycle lifecycle() const override { return life_.lifecycle(); }
  void configure() override { life_.configure(); }
  void activate() override { life_.activate(); }
  void deactivate() override { life_.deactivate(); }
  devices::TreadmillFeedback read() override {
    devices::TreadmillFeedback fb;
    const treadmill_t* m = RecordedLog::latest_due(log_.treadmill, now_);
    if (!m) {
      fb.state = devices::DriveState::OperationEnabled;  // before the first recorded report
      return fb;
    }
    fb.fresh = m->utime != last_utime_;
    last_utime_ = m->utime;
    fb.t_us = m->utime;
    fb.speed_mps = m->actual_speed_mps;
    fb.state = static_cast<devices::DriveState>(m->drive_state);
    return fb;
  }
  void write(double) override {}

 private:
  RecordedLog& log_;
  const int64_t& now_;
  RecordedLifecycle life_;
  int64_t last_utime_ = -1;
};

RecordedPlant::RecordedPlant(RecordedLog& log)
    : log_(log),
      lift_(std::make_unique<Lift>(log, now_us_)),
      force_(std::make_unique<Force>(log, now_us_)),
      belt_(std::make_unique<Belt>(log, now_us_)) {}

RecordedPlant::~RecordedPlant() = default;

void RecordedPlant::advance(double dt_s) {
  now_us_ += seconds_to_us(dt_s);
  log_.fill_until(now_us_);
}

double RecordedPlant::true_harness_force_n() const { return std::numeric_limits<double>::quiet_NaN(); }
double RecordedPlant::true_pelvis_height_m() const { return std::numeric_limits<double>::quiet_NaN(); }
double RecordedPlant::true_lift_position_m() const { return std::numeric_limits<double>::quiet_NaN(); }

void RecordedPlant::inject(const std::string& fault) {
  throw Error("replay: cannot inject the fault '" + fault + "' into a recording (use --resimulate)");
}

devices::LiftDrive& RecordedPlant::lift() { return *lift_; }
devices::LoadCell& RecordedPlant::load_cell() { return *force_; }
devices::TreadmillDrive& RecordedPlant::treadmill() { return *belt_; }

session::PlantFactory recorded_plant_factory(RecordedLog& log) {
  return [&log](const session::PlantSetup&) -> std::unique_ptr<session::PlantLink> {
    return std::make_unique<RecordedPlant>(log);
  };
}

}  // namespace bws::replay
