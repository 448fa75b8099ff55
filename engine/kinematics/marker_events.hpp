#pragma once
// Reference gait events from motion-capture markers, for judging the IMU
// event detector (segmentation.hpp) against a recording made by others.
//
// Method: Zeni, Richards and Higginson 2008 ("Two simple methods for
// determining gait events during treadmill and overground walking using
// kinematic data"). Along the walking direction, relative to the pelvis:
//   * heel strike = a maximum of the heel marker's position (foot furthest
//     forward);
//   * toe-off = a minimum of the toe marker's position (foot furthest back).
// Overground, the walking direction is the pelvis's own horizontal velocity,
// so turns are followed; events where the pelvis turns fast or walks slowly
// are kept but marked as not `straight`, since the method assumes straight
// walking.
//
// Inputs : marker positions per frame (metres, z up, uniform rate).
// Outputs: events in time order per side, sub-frame (parabola through the
//          extremum and its neighbours).

#include "core/types.hpp"
#include "kinematics/segmentation.hpp"

#include <array>
#include <vector>

namespace bws::kinematics {

struct MarkerFrame {
  double t_s = 0.0;
  Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 2> heel{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};  // by Side
  std::array<Eigen::Vector3d, 2> toe{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

struct MarkerEventOptions {
  double direction_window_s = 0.5;   // pelvis displacement over this span gives the walking direction
  double extremum_half_window_s = 0.25;  // an extremum is the extreme value within +- this
  double min_speed_mps = 0.3;        // slower: not straight walking
  double max_turn_rate_deg_s = 30.0; // faster heading change: not straight walking
};

struct MarkerEvent {
  EventKind kind = EventKind::HeelStrike;  // HeelStrike or ToeOff
  Side side = Side::Right;
  double t_s = 0.0;
  bool straight = true;  // walking straight and fast enough for the method
};

// Throws bws::Error when the frames are too few for the windows, or their
// times are not uniform and increasing.
std::vector<MarkerEvent> zeni_events(const std::vector<MarkerFrame>& frames, const MarkerEventOptions& opt = {});

}  // namespace bws::kinematics
