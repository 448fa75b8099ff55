#include "subject/anthropometrics.hpp"

#include "core/error.hpp"

#include <cmath>
#include <sstream>

namespace bws::subject {
namespace {

void check_range(const char* field, double v, double lo, double hi, const char* unit) {
  if (!(v >= lo && v <= hi)) {
    std::ostringstream os;
    os << field << " = " << v << " is outside " << lo << " .. " << hi << " " << unit;
    throw Error(os.str());
  }
}

// Winter's table (Drillis & Contini), fractions of body height.
constexpr double kThigh = 0.245, kShank = 0.246, kAnkle = 0.039, kFoot = 0.152;
constexpr double kWinterLeg = kThigh + kShank + kAnkle;  // 0.530
// Foot lever arms and hip-joint-centre spacing: this model's own proportions
// (heel lever ~ 1/5, forefoot lever ~ 3/5 of foot length; hip centres ~ 0.11 H apart).
constexpr double kHeelOfFoot = 0.20, kForefootOfFoot = 0.58, kHipWidth = 0.11;
constexpr double kSmoothMax_m = 0.001;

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
  g.hip_width_m = kHipWidth * a.height_m;
  g.mass_kg = a.mass_kg;
  return g;
}

double ankle_height_above_belt(const BodyGeometry& g, double pitch) {
  const double c = g.ankle_height_m * std::cos(pitch);
  const double heel = c + g.heel_m * std::sin(pitch);
  const double fore = c - g.forefoot_m * std::sin(pitch);
  const double half = 0.5 * (heel - fore);
  return 0.5 * (heel + fore) + std::sqrt(half * half + kSmoothMax_m * kSmoothMax_m) - kSmoothMax_m;
}

}  // namespace bws::subject
