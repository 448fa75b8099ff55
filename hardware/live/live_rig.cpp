#include "hardware/live/live_rig.hpp"

#include "core/error.hpp"

#include <cmath>
#include <limits>

namespace bws::live {
namespace {

devices::ImuReceiverConfig with_nodes(devices::ImuReceiverConfig c, const DeviceConfig& device) {
  c.first_node = static_cast<uint8_t>(device.can.imu_first_node);
  return c;
}

}  // namespace

LiveRig::LiveRig(const DeviceConfig& device, const can::BusSpec& bus, Clock& clock, devices::ImuReceiverConfig imu)
    : device_(device),
      clock_(clock),
      imu_cfg_(with_nodes(imu, device)),
      outside_(can::open_bus(bus, &clock)),
      bridge_port_(hub_.connect("bus_bridge")),
      imu_port_(hub_.connect("imu_receiver")),
      bridge_(*outside_, *bridge_port_),
      imu_(*imu_port_, imu_cfg_),
      master_(hub_, clock, device_, [this] { pump(); }) {
  // Frames bridged in keep the kernel's arrival time (can/rx_timestamp.hpp):
  // the receiver's clock alignment and the load cell's freshness see when a
  // frame reached the machine, not how late the engine got round to it.
  hub_.keep_sender_stamps(true);
}

LiveRig::~LiveRig() = default;

void LiveRig::pump() {
  receive();
  bridge_.to_outside();
}

int64_t LiveRig::session_us() const { return (clock_.now_ns() - session_start_ns_) / 1000; }

void LiveRig::poll_imus() {
  if (!session_started_) {
    can::Frame ignored;  // before the session clock starts: nothing to place the samples on
    while (imu_port_->receive(ignored)) {
    }
    return;
  }
  devices::ImuTick t;
  while (imu_.poll(session_us(), t)) ticks_[static_cast<size_t>(n_ticks_++ % kTicksHeld)] = t;
}

void LiveRig::receive() { bridge_.from_outside([this](const can::Frame&) { ++foreign_sim_frames_; }); }

void LiveRig::advance(double) {
  pump();
  master_.drain_rig_port();
  poll_imus();
}

const devices::ImuTick* LiveRig::imu_tick_for(double session_t_s) {
  if (!session_started_) {
    poll_imus();  // drops what came before
    session_started_ = true;
    session_start_ns_ = clock_.now_ns() - static_cast<int64_t>(std::llround(session_t_s * 1e9));
    imu_.set_stamp_origin_us(session_start_ns_ / 1000);
  }
  pump();
  poll_imus();
  const double t_s = session_t_s - static_cast<double>(imu_cfg_.output_delay_us) * 1e-6;
  const devices::ImuTick* best = nullptr;
  for (long i = std::max(0L, n_ticks_ - kTicksHeld); i < n_ticks_; ++i) {
    const devices::ImuTick& k = ticks_[static_cast<size_t>(i % kTicksHeld)];
    if (k.frame.t_s <= t_s + 1e-9 && (!best || k.frame.t_s > best->frame.t_s)) best = &k;
  }
  return best;
}

double LiveRig::true_harness_force_n() const { return std::numeric_limits<double>::quiet_NaN(); }
double LiveRig::true_pelvis_height_m() const { return std::numeric_limits<double>::quiet_NaN(); }
double LiveRig::true_lift_position_m() const { return std::numeric_limits<double>::quiet_NaN(); }

void LiveRig::inject(const std::string& fault) {
  throw Error("fault '" + fault + "' cannot be injected into the live rig on " + outside_->name() +
              " (faults are for simulated rigs)");
}

bool LiveRig::bus_off() const { return outside_->state() == can::BusState::BusOff; }

bool LiveImuSource::next(double t_s, session::SourceSample& out) {
  if (!rig_) throw Error("live IMU source: no rig attached (a hardware session needs its lift)");
  const double delay_s = static_cast<double>(rig_->imu_output_delay_us()) * 1e-6;
  const devices::ImuTick* tick = rig_->imu_tick_for(t_s);
  sample_ = subject::WalkerSample{};
  sample_.t_s = t_s;
  sample_.walking = t_s >= stand_s_;
  imu_ = subject::ImuSimulator::Output{};
  if (tick && t_s - delay_s - tick->frame.t_s < 0.5 * delay_s) {
    imu_.frame = tick->frame;
  } else {
    imu_.frame.valid.fill(false);  // no tick near enough: every sensor stale
  }
  imu_.frame.t_s = t_s;  // on the session clock, like every other sample
  out.walker = &sample_;
  out.imu = &imu_;
  out.has_truth = false;
  out.has_foot = false;
  return true;
}

session::PlantFactory live_rig_factory(const can::BusSpec& bus, Clock& clock, LiveImuSource& source) {
  return [bus, &clock, &source](const session::PlantSetup& setup) {
    auto rig = std::make_unique<LiveRig>(setup.device, bus, clock);
    source.attach(rig.get());
    return std::unique_ptr<session::PlantLink>(std::move(rig));
  };
}

}  // namespace bws::live
