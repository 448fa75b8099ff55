#pragma once
// Frame validation shared by every back-end: a frame with dlc > 8, an
// identifier outside its 11/29-bit range or unknown flag bits is refused, and
// the refusal is counted by reason so a trace or a test can say why.
// Allocation-free: called from send()/receive() on the control thread.

#include "hardware/can/bus.hpp"

#include <array>
#include <cstdint>
#include <string>

namespace bws::can {

enum class FrameFault : uint8_t {
  None,
  LengthOver8,          // dlc > 8
  StandardIdOver11Bits, // id > 0x7FF without kExtended
  ExtendedIdOver29Bits, // id > 0x1FFFFFFF with kExtended
  UnknownFlags,         // flag bits other than kRemote | kExtended | kError
  ErrorFrameOnSend,     // error frames are reported by a controller, never sent
  WrongDatagramSize,    // UDP bridge: datagram is not exactly 16 bytes
};
constexpr size_t kFrameFaultCount = 7;

const char* frame_fault_text(FrameFault f);

// Checks a frame as received or as it would go on the wire.
FrameFault check_frame(const Frame& f);
// check_frame plus the rules for a frame an application sends.
FrameFault check_outgoing(const Frame& f);

// Per-reason counts of refused frames, and the last one (reason + the
// offending value: the dlc, the id or the datagram size).
class FrameRejects {
 public:
  void count(FrameFault f, uint64_t value) {
    ++counts_[static_cast<size_t>(f)];
    last_ = f;
    last_value_ = value;
  }
  uint64_t count_of(FrameFault f) const { return counts_[static_cast<size_t>(f)]; }
  uint64_t total() const;
  FrameFault last() const { return last_; }
  // "dlc 9 > 8 (value 9)"-style text of the last refusal; "" if none. Formats:
  // call it off the control thread.
  std::string last_error() const;

 private:
  std::array<uint64_t, kFrameFaultCount> counts_{};
  FrameFault last_ = FrameFault::None;
  uint64_t last_value_ = 0;
};

}  // namespace bws::can
