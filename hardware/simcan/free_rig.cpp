#include "hardware/simcan/free_rig.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"

#include <algorithm>
#include <cmath>

namespace bws::simcan {
namespace {

constexpr double kMaxStandS = 600.0;  // the walker's longest standing window
constexpr double kTautAboveMarginM = 0.001;
constexpr double kStopS = 1.0;  // belt stopped this long: the walker stands again

subject::WalkerConfig standing_config(subject::WalkerConfig w, double stand_s) {
  w.stand_s = stand_s;
  w.speed_mps = std::clamp(w.speed_mps, 0.4, 1.8);
  return w;
}

}  // namespace

session::PlantSetup free_rig_setup(const FreeRigOptions& o) {
  const subject::VirtualWalker probe(standing_config(o.walker, 1.0), o.seed);
  session::PlantSetup s;
  s.device = o.device;
  s.body_mass_kg = o.walker.body.mass_kg;
  s.standing_pelvis_m = probe.body().leg_length_m;
  s.initial_lift_m =
      s.standing_pelvis_m + o.device.harness.rest_length_m + o.device.harness.slack_margin_m + kTautAboveMarginM;
  s.seed = o.seed;
  return s;
}

FreeRig::FreeRig(can::Bus& outside, const FreeRigOptions& options)
    : opt_(options),
      port_(hub_.connect("bus_bridge")),
      side_(hub_, free_rig_setup(options)),
      bridge_(outside, *port_),
      imu_(options.mounting, options.imu, options.seed ^ 0x5a5a5a5aULL) {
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
  walker_ = new_walker(kMaxStandS);
}

FreeRig::~FreeRig() = default;

std::unique_ptr<subject::VirtualWalker> FreeRig::new_walker(double stand_s) {
  auto w = std::make_unique<subject::VirtualWalker>(standing_config(opt_.walker, stand_s), opt_.seed);
  walker_speed_ = w->config().speed_mps;
  return w;
}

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
    // The belt moves: a fresh walker (same body and seed) steps off from standing.
    walker_ = new_walker(0.0);
    walker_t0_s_ = t_s;
    walking_ = true;
  } else if (!walking_ && t_s - walker_t0_s_ > kMaxStandS - 1.0) {
    walker_ = new_walker(kMaxStandS);  // still standing: the same standing pose, on a new window
    walker_t0_s_ = t_s;
  }
  if (walking_ && belt <= opt_.start_walking_mps) {
    // The belt has stopped: after kStopS the subject stands again, so the
    // next session's standing calibration sees a standing subject.
    if (belt_stopped_s_ < 0) belt_stopped_s_ = t_s;
    if (t_s - belt_stopped_s_ >= kStopS) {
      walker_ = new_walker(kMaxStandS);
      walker_t0_s_ = t_s;
      walking_ = false;
    }
  } else {
    belt_stopped_s_ = -1;
  }
  if (walking_) {
    const double v = std::clamp(belt, 0.4, 1.8);
    if (std::abs(v - walker_speed_) > 0.01) {
      walker_->set_speed(v);
      walker_speed_ = v;
    }
  }
  const subject::WalkerSample& s = walker_->step();
  side_.push_walker_sample(t_s, s.com_height_m);
  const subject::ImuSimulator::Output& m = imu_.measure(s);
  for (int k = 0; k < kNumSegments; ++k)
    if (m.frame.valid[k]) imu_nodes_[k]->sample(t_us, m.frame.q_ws[k]);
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
