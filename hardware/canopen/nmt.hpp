#pragma once
// NMT (CiA 301 §7.2.8): the master's node-control commands and the states a
// node reports in its heartbeat. NmtMaster sends from the caller's tick: one
// frame per call, no allocation, never blocks.

#include "hardware/can/bus.hpp"

#include <cstdint>

namespace bws::canopen {

enum class NmtCommand : uint8_t {
  Start = 0x01,
  Stop = 0x02,
  EnterPreOperational = 0x80,
  ResetNode = 0x81,
  ResetCommunication = 0x82,
};

// Heartbeat / boot-up state byte (bit 7, the node-guarding toggle, masked off).
enum class NmtState : uint8_t { BootUp = 0x00, Stopped = 0x04, Operational = 0x05, PreOperational = 0x7F };

// "start", "stop", "enter pre-operational", ...; nullptr for an unknown byte.
const char* nmt_command_name(uint8_t command);
// "boot-up", "stopped", "operational", "pre-operational"; nullptr if unknown.
const char* nmt_state_name(uint8_t state);

// The NMT frame: COB-ID 0, [command, node]; node 0 addresses all nodes.
can::Frame nmt_frame(NmtCommand command, uint8_t node);

class NmtMaster {
 public:
  explicit NmtMaster(can::Bus& bus) : bus_(bus) {}
  // Each returns false if the bus refused the frame (counted in failed()).
  bool command(NmtCommand c, uint8_t node);
  bool start(uint8_t node) { return command(NmtCommand::Start, node); }
  bool stop(uint8_t node) { return command(NmtCommand::Stop, node); }
  bool enter_pre_operational(uint8_t node) { return command(NmtCommand::EnterPreOperational, node); }
  bool reset_node(uint8_t node) { return command(NmtCommand::ResetNode, node); }
  bool reset_communication(uint8_t node) { return command(NmtCommand::ResetCommunication, node); }
  uint64_t failed() const { return failed_; }

 private:
  can::Bus& bus_;
  uint64_t failed_ = 0;
};

}  // namespace bws::canopen
