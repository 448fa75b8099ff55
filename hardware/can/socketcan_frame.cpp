#include "hardware/can/socketcan_frame.hpp"

#include <linux/can.h>

#include <cstring>

namespace bws::can {

static_assert(sizeof(struct can_frame) == kSocketCanFrameSize, "struct can_frame is 16 bytes");

void encode_socketcan(const Frame& f, uint8_t out[kSocketCanFrameSize]) {
  struct can_frame cf;
  std::memset(&cf, 0, sizeof cf);
  cf.can_id = f.id;
  if (f.flags & Frame::kExtended) cf.can_id |= CAN_EFF_FLAG;
  if (f.flags & Frame::kRemote) cf.can_id |= CAN_RTR_FLAG;
  if (f.flags & Frame::kError) cf.can_id |= CAN_ERR_FLAG;
  cf.can_dlc = f.len;
  std::memcpy(cf.data, f.data, f.len <= 8 ? f.len : 8);
  std::memcpy(out, &cf, sizeof cf);
}

FrameFault decode_socketcan(const uint8_t in[kSocketCanFrameSize], Frame& f) {
  struct can_frame cf;
  std::memcpy(&cf, in, sizeof cf);
  f = Frame{};
  f.flags = static_cast<uint8_t>(((cf.can_id & CAN_EFF_FLAG) ? Frame::kExtended : 0) |
                                 ((cf.can_id & CAN_RTR_FLAG) ? Frame::kRemote : 0) |
                                 ((cf.can_id & CAN_ERR_FLAG) ? Frame::kError : 0));
  f.id = (f.flags & (Frame::kExtended | Frame::kError)) ? (cf.can_id & CAN_EFF_MASK) : (cf.can_id & ~(CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG));
  f.len = cf.can_dlc;
  if (f.len > 8) return FrameFault::LengthOver8;
  std::memcpy(f.data, cf.data, f.len);
  return check_frame(f);
}

}  // namespace bws::can
