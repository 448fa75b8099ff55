#include "hardware/canopen/nmt.hpp"

#include "hardware/canopen/cob_id.hpp"

namespace bws::canopen {

const char* nmt_command_name(uint8_t command) {
  switch (command) {
    case 0x01: return "start";
    case 0x02: return "stop";
    case 0x80: return "enter pre-operational";
    case 0x81: return "reset node";
    case 0x82: return "reset communication";
    default: return nullptr;
  }
}

const char* nmt_state_name(uint8_t state) {
  switch (state & 0x7F) {
    case 0x00: return "boot-up";
    case 0x04: return "stopped";
    case 0x05: return "operational";
    case 0x7F: return "pre-operational";
    default: return nullptr;
  }
}

can::Frame nmt_frame(NmtCommand command, uint8_t node) {
  can::Frame f;
  f.id = kNmtCobId;
  f.len = 2;
  f.data[0] = static_cast<uint8_t>(command);
  f.data[1] = node;
  return f;
}

bool NmtMaster::command(NmtCommand c, uint8_t node) {
  if (node > 127 || !bus_.send(nmt_frame(c, node))) {
    ++failed_;
    return false;
  }
  return true;
}

}  // namespace bws::canopen
