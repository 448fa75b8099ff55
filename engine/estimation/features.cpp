#include "estimation/features.hpp"

#include "core/error.hpp"

#include <cmath>

namespace bws::estimation {
namespace {
std::string bad(float v) { return std::isnan(v) ? "nan" : std::isinf(v) ? "inf" : std::to_string(v); }
}  // namespace

const char* feature_name(int f) {
  static const char* names[kInputFeatures] = {"leg_ratio", "speed_mps", "hip_flexion_deg", "knee_flexion_deg"};
  return f >= 0 && f < kInputFeatures ? names[f] : "feature";
}

void check_pair(const CyclePair& p, size_t pair_index) {
  // Messages are built only on failure: this runs per pair, allocation-free.
  auto at = [&] { return "pair " + std::to_string(pair_index) + ": "; };
  if (!std::isfinite(p.leg_ratio) || !(p.leg_ratio > 0)) throw Error(at() + "leg_ratio is " + bad(p.leg_ratio));
  if (!std::isfinite(p.speed_mps) || !(p.speed_mps > 0)) throw Error(at() + "speed_mps is " + bad(p.speed_mps));
  if (!std::isfinite(p.height_m) || !(p.height_m > 0)) throw Error(at() + "height_m is " + bad(p.height_m));
  auto series = [&](const std::array<float, kCyclePoints>& a, const char* name) {
    for (int i = 0; i < kCyclePoints; ++i)
      if (!std::isfinite(a[static_cast<size_t>(i)]))
        throw Error(at() + name + "[" + std::to_string(i) + "] is " + bad(a[static_cast<size_t>(i)]));
  };
  series(p.hip_flexion_deg, "hip_flexion_deg");
  series(p.knee_flexion_deg, "knee_flexion_deg");
  series(p.com_next, "com_next");
}

void pair_features(const CyclePair& p, size_t pair_index, float* features) {
  check_pair(p, pair_index);
  for (size_t i = 0; i < kCyclePoints; ++i) {
    float* r = features + i * kInputFeatures;
    r[0] = p.leg_ratio;
    r[1] = p.speed_mps;
    r[2] = p.hip_flexion_deg[i];
    r[3] = p.knee_flexion_deg[i];
  }
}

void check_features(const float* features, int steps, int inputs, const char* context) {
  for (int i = 0; i < steps; ++i)
    for (int f = 0; f < inputs; ++f) {
      const float v = features[i * inputs + f];
      if (!std::isfinite(v))
        throw Error(std::string(context) + ": point " + std::to_string(i) + " " +
                    (inputs == kInputFeatures ? feature_name(f) : ("feature " + std::to_string(f)).c_str()) +
                    " is " + bad(v));
    }
}

}  // namespace bws::estimation
