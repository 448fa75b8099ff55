#pragma once
// Turns any CAN frame into one human-readable line, for `bws can dump`, logs
// and test failure messages: NMT, SYNC, TIME, EMCY (code text), TPDO/RPDO,
// SDO request/response with command specifier, index:sub, value and abort
// text, heartbeat with NMT state, LSS, 29-bit and error frames. Formats
// strings: not for the control thread.

#include "hardware/can/bus.hpp"

#include <string>

namespace bws::canopen {

// The meaning, e.g. "SDO upload response node 1 0x6041:00 expedited 2 bytes = 0x0237 (567)".
std::string describe_frame(const can::Frame& f);
// Time [s] from t_us, id, [len], raw bytes, meaning:
//   "    1.234567  581  [8]  4B 41 60 00 37 02 00 00  SDO upload response ..."
std::string trace_line(const can::Frame& f);

}  // namespace bws::canopen
