#include "hardware/simcan/udp_rig.hpp"

#include "core/clock.hpp"
#include "core/error.hpp"
#include "hardware/simcan/drive_side.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unistd.h>

namespace bws::simcan {
namespace {

using WallClock = std::chrono::steady_clock;

// Distinguishes this session's READY from a stale one (a previous session, or
// another engine on the same ports): process id and a per-process counter.
uint32_t next_token() {
  static uint32_t counter = 0;
  return (static_cast<uint32_t>(::getpid()) << 12) ^ ++counter;
}

std::unique_ptr<can::Bus> open_udp(const can::BusSpec& spec) {
  if (spec.kind != can::BusSpec::Kind::Udp)
    throw Error("drive bus " + can::to_string(spec) + ": the separate drive process is reached over udp:BASE[:SLOT] only");
  return can::open_bus(spec);
}

}  // namespace

UdpRig::UdpRig(const session::PlantSetup& setup, const can::BusSpec& spec, UdpRigOptions options)
    : opt_(options),
      hub_(&clock_),
      bridge_port_(hub_.connect("udp_bridge")),
      udp_(open_udp(spec)),
      bridge_(*udp_, *bridge_port_) {
  master_ = std::make_unique<MasterSide>(hub_, clock_, setup.device, [this] { exchange(0); });
  lift_um_ = to_um(setup.initial_lift_m);
  handshake(setup, spec);
}

UdpRig::~UdpRig() {
  if (ready_) udp_->send(encode_end(token_));  // best effort: a drive process that is gone needs no goodbye
}

void UdpRig::send_outside(const can::Frame& f, const char* what) {
  if (!udp_->send(f)) throw Error(udp_->name() + ": could not send the " + what + " frame to the drive process");
}

void UdpRig::handshake(const session::PlantSetup& setup, const can::BusSpec& spec) {
  token_ = next_token();
  Body body;
  body.mass_g = static_cast<uint32_t>(std::llround(std::max(0.0, setup.body_mass_kg) * 1e3));
  body.standing_pelvis_um = to_um(setup.standing_pelvis_m);
  Start start;
  start.initial_lift_um = to_um(setup.initial_lift_m);
  start.token = token_;
  const auto t0 = WallClock::now();
  auto next_send = t0;
  while (!ready_) {
    const auto now = WallClock::now();
    if (now - t0 > std::chrono::milliseconds(opt_.setup_timeout_ms))
      throw Error("no `bws sim-drive` answered on " + udp_->name() + " within " +
                  std::to_string(opt_.setup_timeout_ms) + " ms (start one on another slot of the same bus: bws sim-drive --bus udp:" +
                  std::to_string(spec.base_port) + ":" + std::to_string(spec.slot == 1 ? 0 : 1) + ":" +
                  std::to_string(spec.slots) + ")");
    if (now >= next_send) {
      udp_->send(encode(body));
      udp_->send(encode_seed(setup.seed));
      udp_->send(encode(start));
      next_send = now + std::chrono::milliseconds(opt_.setup_resend_ms);
    }
    if (!bridge_.from_outside([this](const can::Frame& f) { on_sim_frame(f); })) idle_pause();
  }
}

void UdpRig::on_sim_frame(const can::Frame& f) {
  switch (sim_kind(f)) {
    case SimFrame::Ready: {
      Ready r;
      if (!decode(f, r) || r.token != token_) return;  // not ours
      if (r.faults != DriveSide::fault_names().size())
        throw Error("the drive process on " + udp_->name() + " knows " + std::to_string(r.faults) +
                    " plant faults, this engine " + std::to_string(DriveSide::fault_names().size()) +
                    ": run the same bws build on both sides");
      ready_ = true;
      return;
    }
    case SimFrame::Truth: decode(f, truth_); return;
    case SimFrame::Ack: {
      Ack a;
      if (!decode(f, a)) return;
      lift_um_ = a.lift_um;
      if (a.sequence == sequence_) acked_ = true;
      return;
    }
    default: return;  // frames only the drive process takes
  }
}

void UdpRig::exchange(uint16_t plant_advance_us) {
  bridge_.to_outside();
  const int64_t now_us = clock_.now_ns() / 1000;
  StepRequest step;
  step.node_advance_us = static_cast<uint32_t>(std::max<int64_t>(0, now_us - nodes_at_us_));
  step.plant_advance_us = plant_advance_us;
  step.sequence = ++sequence_;
  nodes_at_us_ = now_us;
  acked_ = false;
  send_outside(encode(step), "STEP");
  const auto deadline = WallClock::now() + std::chrono::milliseconds(opt_.step_timeout_ms);
  while (!acked_) {
    if (bridge_.from_outside([this](const can::Frame& f) { on_sim_frame(f); })) continue;
    if (WallClock::now() > deadline)
      throw Error("the drive process on " + udp_->name() + " did not acknowledge step " + std::to_string(sequence_) +
                  " within " + std::to_string(opt_.step_timeout_ms) + " ms (is `bws sim-drive` still running?)");
    idle_pause();
  }
}

void UdpRig::on_walker_sample(double t_s, double com_height_m) {
  PelvisSample p;
  p.t_us = static_cast<uint32_t>(static_cast<uint64_t>(seconds_to_us(t_s)));
  p.height_um = to_um(com_height_m);
  send_outside(encode(p), "PELVIS");
}

void UdpRig::advance(double dt_s) {
  if (!(dt_s > 0.0 && dt_s <= 1e-3))
    throw Error("UDP rig: advance(" + std::to_string(dt_s) + " s) needs 0 < dt <= 1 ms");
  const auto dt_us = static_cast<uint16_t>(seconds_to_us(dt_s));
  master_->drain_rig_port();
  exchange(dt_us);
  clock_.advance(static_cast<int64_t>(dt_us) * 1000);
}

void UdpRig::inject(const std::string& fault) {
  if (fault == "bus_off") {
    hub_.set_bus_off(true);
    bus_off_ = true;
    return;
  }
  const auto& names = DriveSide::fault_names();
  const auto it = std::find(names.begin(), names.end(), fault);
  if (it == names.end()) throw Error("unknown plant fault '" + fault + "'");
  send_outside(encode_fault(static_cast<uint8_t>(it - names.begin())), "FAULT");
}

std::vector<std::string> UdpRig::fault_names() const { return can_rig_fault_names(); }

session::PlantFactory udp_rig_factory(const can::BusSpec& spec, UdpRigOptions options) {
  return [spec, options](const session::PlantSetup& setup) -> std::unique_ptr<session::PlantLink> {
    return std::make_unique<UdpRig>(setup, spec, options);
  };
}

}  // namespace bws::simcan
