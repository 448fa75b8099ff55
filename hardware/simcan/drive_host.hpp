#pragma once
// DriveHost: the drive process of `bws sim-drive` (docs/sim-drive.md). It
// owns the plant and its nodes (DriveSide) on an in-process hub, bridged onto
// the outside bus (UDP), and follows the engine's simulation-only frames
// (sim_frames.hpp): BODY/SEED/START build a fresh plant for a session and
// answer READY; PELVIS feeds the walker's pelvis path; STEP ticks the nodes
// and advances the plant, then sends the nodes' answers, TRUTH and ACK; FAULT
// injects a drive-side fault; END closes the session. CAN frames from outside
// go onto the hub in arrival order, so a STEP sees every frame sent before it.
//
// Bad input never stops the host: a malformed or out-of-order simulation
// frame, or one the plant refuses (bws::Error), is counted and its text kept
// in last_error(); CAN frames with no session open are dropped (the nodes are
// "powered off").

#include "core/device_config.hpp"
#include "hardware/can/bus.hpp"
#include "hardware/can/virtual_bus.hpp"
#include "hardware/simcan/bridge.hpp"
#include "hardware/simcan/drive_side.hpp"
#include "hardware/simcan/sim_frames.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace bws::simcan {

class DriveHost {
 public:
  DriveHost(can::Bus& outside, const DeviceConfig& device) : outside_(outside), device_(device) {}

  // Handles everything waiting on the outside bus. Returns whether anything arrived.
  bool poll();

  bool in_session() const { return session_ != nullptr; }
  int sessions_started() const { return started_; }
  int sessions_ended() const { return ended_; }
  uint64_t steps() const { return steps_; }
  uint64_t errors() const { return errors_; }
  uint64_t dropped_can_frames() const { return dropped_; }  // CAN frames with no session open
  const std::string& last_error() const { return last_error_; }
  DriveSide* drive_side() { return session_ ? &session_->side : nullptr; }

 private:
  struct Session {
    Session(can::Bus& outside, const session::PlantSetup& setup, uint32_t session_token)
        : port(hub.connect("udp_bridge")), side(hub, setup), bridge(outside, *port), token(session_token) {}
    can::VirtualBus::Hub hub;
    std::unique_ptr<can::VirtualBus> port;
    DriveSide side;
    Bridge bridge;
    uint32_t token;
    int64_t node_us = 0;
    int64_t pelvis_us = 0;
    bool have_pelvis = false;
  };

  void on_sim_frame(const can::Frame& f);
  void handle(const can::Frame& f);
  void start(const Start& s);
  void step(const StepRequest& r);
  void refuse(const std::string& why);

  can::Bus& outside_;
  DeviceConfig device_;
  std::unique_ptr<Session> session_;
  Body body_;
  bool have_body_ = false;
  uint64_t seed_ = 1;
  int started_ = 0, ended_ = 0;
  uint64_t steps_ = 0, errors_ = 0, dropped_ = 0;
  std::string last_error_;
};

}  // namespace bws::simcan
