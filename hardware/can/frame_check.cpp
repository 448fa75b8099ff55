#include "hardware/can/frame_check.hpp"

#include <cstdio>

namespace bws::can {

const char* frame_fault_text(FrameFault f) {
  switch (f) {
    case FrameFault::None: return "ok";
    case FrameFault::LengthOver8: return "data length code above 8";
    case FrameFault::StandardIdOver11Bits: return "standard identifier above 0x7FF (11 bits)";
    case FrameFault::ExtendedIdOver29Bits: return "extended identifier above 0x1FFFFFFF (29 bits)";
    case FrameFault::UnknownFlags: return "unknown flag bits";
    case FrameFault::ErrorFrameOnSend: return "error frames cannot be sent";
    case FrameFault::WrongDatagramSize: return "datagram is not a 16-byte SocketCAN frame";
  }
  return "unknown fault";
}

FrameFault check_frame(const Frame& f) {
  constexpr uint8_t kKnown = Frame::kRemote | Frame::kExtended | Frame::kError;
  if (f.flags & ~kKnown) return FrameFault::UnknownFlags;
  if (f.len > 8) return FrameFault::LengthOver8;
  if (f.flags & Frame::kError) return FrameFault::None;  // id holds error classes
  if (f.flags & Frame::kExtended) {
    if (f.id > 0x1FFFFFFFu) return FrameFault::ExtendedIdOver29Bits;
  } else if (f.id > 0x7FFu) {
    return FrameFault::StandardIdOver11Bits;
  }
  return FrameFault::None;
}

FrameFault check_outgoing(const Frame& f) {
  const FrameFault fault = check_frame(f);
  if (fault != FrameFault::None) return fault;
  if (f.flags & Frame::kError) return FrameFault::ErrorFrameOnSend;
  return FrameFault::None;
}

uint64_t FrameRejects::total() const {
  uint64_t n = 0;
  for (size_t i = 1; i < counts_.size(); ++i) n += counts_[i];
  return n;
}

std::string FrameRejects::last_error() const {
  if (last_ == FrameFault::None) return "";
  char buf[160];
  switch (last_) {
    case FrameFault::LengthOver8:
      std::snprintf(buf, sizeof buf, "%s (dlc %llu)", frame_fault_text(last_),
                    static_cast<unsigned long long>(last_value_));
      break;
    case FrameFault::WrongDatagramSize:
      std::snprintf(buf, sizeof buf, "%s (%llu bytes)", frame_fault_text(last_),
                    static_cast<unsigned long long>(last_value_));
      break;
    default:
      std::snprintf(buf, sizeof buf, "%s (0x%llX)", frame_fault_text(last_),
                    static_cast<unsigned long long>(last_value_));
  }
  return buf;
}

}  // namespace bws::can
