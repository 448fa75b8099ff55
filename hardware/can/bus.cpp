#include "hardware/can/bus.hpp"

namespace bws::can {

const char* bus_state_name(BusState s) {
  switch (s) {
    case BusState::Active: return "error-active";
    case BusState::ErrorPassive: return "error-passive";
    case BusState::BusOff: return "bus-off";
    case BusState::Down: return "down";
  }
  return "unknown";
}

}  // namespace bws::can
