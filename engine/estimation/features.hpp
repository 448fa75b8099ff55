#pragma once
// The network's input matrix for one cycle pair: kCyclePoints rows of
// [leg_ratio, speed_mps, hip_flexion_deg, knee_flexion_deg] (row-major,
// features[i*4 + f]), i.e. cycle k of the pair. Also the target row.

#include "estimation/dataset.hpp"

#include <cstddef>
#include <string>

namespace bws::estimation {

const char* feature_name(int f);  // "leg_ratio", "speed_mps", ...
// Throws bws::Error "pair 3: knee_flexion_deg[17] is nan" for a non-finite
// input or target value, and for a non-positive leg ratio or speed.
void check_pair(const CyclePair& p, size_t pair_index);
// features: kCyclePoints * kInputFeatures floats. Checks the pair first.
void pair_features(const CyclePair& p, size_t pair_index, float* features);
// Throws "<context>: point 17 knee_flexion_deg is inf" for a non-finite value.
void check_features(const float* features, int steps, int inputs, const char* context);

}  // namespace bws::estimation
