#include "subject/anthropometrics.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"

#include <cmath>
#include <sstream>

namespace bws::subject {
namespace {

void check_range(const char* field, double v, double lo, double hi, const char* unit) {
  if (!(v >= lo && v <= hi)) {
    std::ostringstream os;
    os << field << " = " << v << " is outside " << lo << " .. " << hi << (*unit ? " " : "") << unit;
    throw Error(os.str());
  }
}

// Winter's table (Drillis & Contini), fractions of body height.
constexpr double kThigh = 0.245, kShank = 0.246, kAnkle = 0.039, kFoot = 0.152;
constexpr double kWinterLeg = kThigh + kShank + kAnkle;  // 0.530
// Foot lever arms and hip-joint-centre spacing: this model's own proportions
// (heel lever ~ 1/5, forefoot lever ~ 3/5 of foot length; hip centres ~ 0.11 H apart).
constexpr double kHeelOfFoot = 0.20, kForefootOfFoot = 0.58, kHipWidth = 0.11;
// Toe segment: the rest of the foot (heel lever + forefoot lever + toes = foot
// length); the toes lie flat until the toe joint is dorsiflexed by 30 deg
// (this model's choice; push-off in real gait reaches larger toe angles).
constexpr double kToeOfFoot = 1.0 - kHeelOfFoot - kForefootOfFoot, kToeBreak_rad = 30.0 * kPi / 180.0;
constexpr double kSmoothMax_m = 0.001;

double smooth_max(double a, double b) {
  const double half = 0.5 * (a - b);
  return 0.5 * (a + b) + std::sqrt(half * half + kSmoothMax_m * kSmoothMax_m) - kSmoothMax_m;
}

}  // namespace

BodyGeometry BodyGeometry::from(const Anthropometrics& a) {
  check_range("Anthropometrics.height_m", a.height_m, 1.20, 2.20, "m");
  check_range("Anthropometrics.leg_ratio", a.leg_ratio, 0.44, 0.60, "");
  check_range("Anthropometrics.mass_kg", a.mass_kg, 25.0, 200.0, "kg");
  BodyGeometry g{};
  g.leg_length_m = a.leg_ratio * a.height_m;
  const double k = g.leg_length_m / (kWinterLeg * a.height_m);
  g.thigh_m = k * kThigh * a.height_m;
  g.shank_m = k * kShank * a.height_m;
  g.ankle_height_m = g.leg_length_m - g.thigh_m - g.shank_m;  // exact sum by construction
  g.heel_m = kHeelOfFoot * kFoot * a.height_m;
  g.forefoot_m = kForefootOfFoot * kFoot * a.height_m;
  g.toe_m = kToeOfFoot * kFoot * a.height_m;
  g.toe_break_rad = kToeBreak_rad;
  g.hip_width_m = kHipWidth * a.height_m;
  g.mass_kg = a.mass_kg;
  // Golden-section search for the highest ankle on [-90 deg, -toe_break]: one
  // maximum there (the toe lever turning past the vertical). Fixed iteration
  // count, so it is deterministic.
  double lo = -0.5 * kPi, hi = -g.toe_break_rad;
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 80; ++it) {
    const double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
    if (ankle_height_above_belt(g, x1) < ankle_height_above_belt(g, x2)) lo = x1; else hi = x2;
  }
  g.highest_pitch_rad = 0.5 * (lo + hi);
  return g;
}

double ankle_height_above_belt(const BodyGeometry& g, double pitch) {
  const double c = g.ankle_height_m * std::cos(pitch);
  const double heel = c + g.heel_m * std::sin(pitch);
  const double fore = c - g.forefoot_m * std::sin(pitch);
  const double toe = fore + g.toe_m * std::sin(-pitch - g.toe_break_rad);
  // The toe rocker joins by a log-sum-exp (>= both, exactly heel/forefoot while
  // the toe tip is well above the belt, so a flat foot gives the ankle height).
  const double hf = smooth_max(heel, fore);
  const double m = std::max(hf, toe);
  return m + kSmoothMax_m * std::log(std::exp((hf - m) / kSmoothMax_m) + std::exp((toe - m) / kSmoothMax_m));
}

double forefoot_pitch_for_ankle_height(const BodyGeometry& g, double target, bool* reachable) {
  double lo = g.highest_pitch_rad;                           // highest ankle position
  double hi = 0.0;                                           // foot flat, lowest
  const bool below = target <= ankle_height_above_belt(g, hi);
  const bool above = target >= ankle_height_above_belt(g, lo);
  if (reachable) *reachable = !below && !above;
  if (below) return hi;
  if (above) return lo;
  // Fixed iteration count: same input, same bits (2^-52 of ~1.2 rad).
  for (int it = 0; it < 52; ++it) {
    const double m = 0.5 * (lo + hi);
    (ankle_height_above_belt(g, m) > target ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

double heel_pitch_for_ankle_height(const BodyGeometry& g, double target, bool* reachable) {
  double lo = 0.0;                                   // foot flat, lowest
  double hi = std::atan2(g.heel_m, g.ankle_height_m);  // ankle straight above the heel, highest
  const bool below = target <= ankle_height_above_belt(g, lo);
  const bool above = target >= ankle_height_above_belt(g, hi);
  if (reachable) *reachable = !below && !above;
  if (below) return lo;
  if (above) return hi;
  for (int it = 0; it < 52; ++it) {
    const double m = 0.5 * (lo + hi);
    (ankle_height_above_belt(g, m) < target ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

}  // namespace bws::subject
