#pragma once
// One CAN bus interface, three back-ends (DESIGN.md §5): SocketCAN for real
// hardware (socketcan_bus.hpp), an in-process virtual bus for tests
// (virtual_bus.hpp), and a UDP bridge that carries the 16-byte SocketCAN frame
// layout over loopback so a simulated node can run in another process
// (udp_bus.hpp).
//
// send() and receive() never block: they are called from the control thread.

#include <cstdint>
#include <string>

namespace bws::can {

// Classic CAN 2.0 frame. Only 11-bit identifiers are used by CANopen; 29-bit
// ones are carried (kExtended) so a trace shows foreign traffic faithfully.
struct Frame {
  uint32_t id = 0;        // 11-bit (or 29-bit with kExtended) identifier
  uint8_t len = 0;        // data length 0..8
  uint8_t flags = 0;      // kRemote | kExtended | kError
  uint8_t data[8] = {};
  int64_t t_us = 0;       // receive timestamp (back-end clock) [us]; 0 on send

  static constexpr uint8_t kRemote = 1, kExtended = 2, kError = 4;
};

enum class BusState : int8_t { Active, ErrorPassive, BusOff, Down };
const char* bus_state_name(BusState s);

class Bus {
 public:
  virtual ~Bus() = default;
  virtual std::string name() const = 0;
  // Queues one frame. Returns false if it could not be queued (bus off,
  // transmit queue full); the caller counts it, it never blocks.
  virtual bool send(const Frame& frame) = 0;
  // Takes the next received frame, if any. Never blocks.
  virtual bool receive(Frame& frame) = 0;
  virtual BusState state() const = 0;
};

}  // namespace bws::can
