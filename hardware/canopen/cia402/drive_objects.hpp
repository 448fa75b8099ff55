#pragma once
// The CiA 402 objects, modes of operation, PDO layout and units the master
// drivers and the simulated drive node agree on (docs/cia402.md).
//
// Units on the wire (device increments):
//   position  1 increment = 1 um    (int32: +-2147 m of range)
//   velocity  1 increment = 1 um/s  (int32)
// A real drive is configured to these by its position factor (0x6093) and
// velocity factor (0x6095); the master converts with the helpers below.

#include <cmath>
#include <cstdint>

namespace bws::cia402 {

// ---- object indices ----------------------------------------------------------
namespace obj {
inline constexpr uint16_t kErrorRegister = 0x1001;
inline constexpr uint16_t kHeartbeatTime = 0x1017;      // producer heartbeat time [ms], u16
inline constexpr uint16_t kRpdoMapping = 0x1600;        // +n for RPDO n+1
inline constexpr uint16_t kTpdoMapping = 0x1A00;        // +n for TPDO n+1
inline constexpr uint16_t kErrorCode = 0x603F;          // u16
inline constexpr uint16_t kControlword = 0x6040;        // u16
inline constexpr uint16_t kStatusword = 0x6041;         // u16
inline constexpr uint16_t kQuickStopOption = 0x605A;    // i16
inline constexpr uint16_t kModesOfOperation = 0x6060;   // i8
inline constexpr uint16_t kModesDisplay = 0x6061;       // i8
inline constexpr uint16_t kPositionActual = 0x6064;     // i32 [inc]
inline constexpr uint16_t kVelocityActual = 0x606C;     // i32 [inc/s]
inline constexpr uint16_t kTargetPosition = 0x607A;     // i32 [inc]
inline constexpr uint16_t kHomeOffset = 0x607C;         // i32 [inc], position reported at home
inline constexpr uint16_t kProfileVelocity = 0x6081;    // u32 [inc/s]
inline constexpr uint16_t kHomingMethod = 0x6098;       // i8
inline constexpr uint16_t kVelocityOffset = 0x60B1;     // i32 [inc/s], CSP velocity feed-forward
inline constexpr uint16_t kTargetVelocity = 0x60FF;     // i32 [inc/s]
}  // namespace obj

// ---- modes of operation (0x6060 / 0x6061) ------------------------------------
enum class Mode : int8_t {
  ProfilePosition = 1,
  Homing = 6,
  CyclicSynchronousPosition = 8,
  CyclicSynchronousVelocity = 9,
};
const char* mode_name(int8_t mode);

// Homing method used by the lift (CiA 402 method 35/37: "current position is
// home"; the simulated drive supports this one, a real lift uses its switch).
inline constexpr int8_t kHomingCurrentPosition = 37;

// ---- units -------------------------------------------------------------------
inline constexpr double kIncrementsPerMetre = 1e6;

// Rounds to the nearest increment and saturates to the int32 range (a NaN maps
// to 0; the envelope upstream never lets one through, this only keeps the
// conversion defined).
inline int32_t to_increments(double metres) {
  const double v = std::nearbyint(metres * kIncrementsPerMetre);
  if (!(v == v)) return 0;
  if (v >= 2147483647.0) return INT32_MAX;
  if (v <= -2147483648.0) return INT32_MIN;
  return static_cast<int32_t>(v);
}
inline double to_metres(int32_t increments) { return increments / kIncrementsPerMetre; }

}  // namespace bws::cia402
