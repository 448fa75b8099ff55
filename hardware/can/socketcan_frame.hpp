#pragma once
// Conversion between bws::can::Frame and the kernel's `struct can_frame`
// (<linux/can.h>): can_id u32 with CAN_EFF_FLAG / CAN_RTR_FLAG / CAN_ERR_FLAG
// in the top bits, can_dlc u8, 3 pad bytes, data[8]: 16 bytes in host byte
// order. The SocketCAN back-end reads and writes this struct; the UDP bridge
// carries exactly these 16 bytes per datagram.

#include "hardware/can/bus.hpp"
#include "hardware/can/frame_check.hpp"

#include <cstddef>
#include <cstdint>

namespace bws::can {

constexpr size_t kSocketCanFrameSize = 16;

// Writes the 16-byte layout. The frame must have passed check_frame().
void encode_socketcan(const Frame& f, uint8_t out[kSocketCanFrameSize]);
// Reads the 16-byte layout; returns the fault (LengthOver8, id range) if the
// bytes do not describe a valid frame, leaving `f` unspecified.
FrameFault decode_socketcan(const uint8_t in[kSocketCanFrameSize], Frame& f);

}  // namespace bws::can
