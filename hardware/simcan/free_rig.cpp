#include "hardware/simcan/free_rig.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"
#include "session/simulation/parked_lift.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace bws::simcan {
namespace {

constexpr double kStopS = 1.0;  // belt stopped this long: the walker stands again

}  // namespace

session::PlantSetup free_rig_setup(const FreeRigOptions& o, const subject::BodyGeometry& body) {
  session::PlantSetup s;
  s.device = o.device;
  s.body_mass_kg = o.walker.body.mass_kg;
  s.standing_pelvis_m = body.leg_length_m;
  s.initial_lift_m = session::parked_lift_m(o.device.harness, s.standing_pelvis_m);
  s.seed = o.seed;
  return s;
}

FreeRig::FreeRig(can::Bus& outside, const FreeRigOptions& options)
    : opt_(options),
      port_(hub_.connect("bus_bridge")),
      feed_(options.walker, options.mounting, options.imu, options.seed),
      side_(hub_, free_rig_setup(options, feed_.body())),
      bridge_(outside, *port_) {
  Rng rng(opt_.seed ^ 0x1d1d1d1dULL);
  for (int k = 0; k < kNumSegments; ++k) {
    imu_ports_[k] = hub_.connect(std::string("imu_") + segment_name(static_cast<Segment>(k)));
    devices::SimImuClock clock;
    clock.offset_us = static_cast<int64_t>(rng.uniform(0.0, 4.0e9));  // anywhere in the 32-bit device time
    clock.drift_ppm = rng.uniform(-opt_.imu_drift_ppm, opt_.imu_drift_ppm);
    imu_nodes_[k] = std::make_unique<devices::SimImuNode>(
        *imu_ports_[k], static_cast<uint8_t>(opt_.device.can.imu_first_node + k), clock, opt_.imu_latency,
        Rng(opt_.seed * 31 + static_cast<uint64_t>(k)));
  }
}

FreeRig::~FreeRig() = default;

double FreeRig::belt_speed_mps() { return side_.plant().belt().velocity_mps(); }

uint64_t FreeRig::imu_samples_sent() const {
  uint64_t n = 0;
  for (const auto& node : imu_nodes_) n += node->sent_samples();
  return n;
}

void FreeRig::sample(int64_t t_us) {
  const double t_s = static_cast<double>(t_us) * 1e-6;
  const double belt = belt_speed_mps();
  if (!walking_ && belt > opt_.start_walking_mps) {
    walking_ = true;  // the belt moves: the subject steps off
  } else if (walking_ && belt <= opt_.start_walking_mps) {
    // The belt has stopped: after kStopS the subject stands again, so the
    // next session's standing calibration sees a standing subject.
    if (belt_stopped_s_ < 0) belt_stopped_s_ = t_s;
    if (t_s - belt_stopped_s_ >= kStopS) walking_ = false;
  }
  if (belt > opt_.start_walking_mps) belt_stopped_s_ = -1;
  feed_.set_walking(walking_);
  feed_.set_speed(belt);
  feed_.pop(last_);  // late (it never is by much): the last sample again
  side_.push_walker_sample(t_s, last_.com_height_m);
  for (int k = 0; k < kNumSegments; ++k)
    if (last_.frame.valid[k]) imu_nodes_[k]->sample(t_us, last_.frame.q_ws[k]);
}

void FreeRig::step(int64_t t_us) {
  bridge_.from_outside([this](const can::Frame&) { ++sim_frames_ignored_; });
  const int64_t period_us = static_cast<int64_t>(std::llround(1e6 / opt_.walker.rate_hz));
  if (last_sample_us_ < 0 || t_us - last_sample_us_ >= period_us) {
    sample(t_us);
    last_sample_us_ = t_us;
  }
  side_.step(t_us, static_cast<double>(kStepUs) * 1e-6);
  for (auto& node : imu_nodes_) node->tick(t_us);
  bridge_.to_outside();
}

}  // namespace bws::simcan
