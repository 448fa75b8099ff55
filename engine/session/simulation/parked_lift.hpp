#pragma once
// Where the lift parks over a standing subject: the harness just taut, 1 mm
// above its slack zone. A simulated session's plant starts there, the rest
// move ends there, and `bws sim-rig`'s plant starts there too.

#include "core/device_config.hpp"

namespace bws::session {

inline constexpr double kTautAboveMarginM = 0.001;

inline double parked_lift_m(const HarnessConfig& harness, double standing_pelvis_m) {
  return standing_pelvis_m + harness.rest_length_m + harness.slack_margin_m + kTautAboveMarginM;
}

}  // namespace bws::session
