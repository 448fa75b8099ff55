#pragma once
// CiA 402 statusword bits for a drive state, as a simulated drive reports them
// (object 0x6041: bits 0-3 ready/switched on/operation enabled/fault, bit 5
// quick stop (active low), bit 6 switch on disabled, bit 9 remote).

#include "core/devices.hpp"

#include <cstdint>

namespace bws::sim {

inline uint16_t statusword_for(devices::DriveState s) {
  constexpr uint16_t kRemote = 0x0200;
  switch (s) {
    case devices::DriveState::NotReadyToSwitchOn: return 0x0000;
    case devices::DriveState::SwitchOnDisabled: return kRemote | 0x0040;
    case devices::DriveState::ReadyToSwitchOn: return kRemote | 0x0021;
    case devices::DriveState::SwitchedOn: return kRemote | 0x0023;
    case devices::DriveState::OperationEnabled: return kRemote | 0x0027;
    case devices::DriveState::QuickStopActive: return kRemote | 0x0007;
    case devices::DriveState::FaultReactionActive: return kRemote | 0x000F;
    case devices::DriveState::Fault: return kRemote | 0x0008;
  }
  return 0;
}

}  // namespace bws::sim
