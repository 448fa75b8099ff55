#pragma once
// The walk the angle-file tests write in each form (CSV, OpenSim, C3D, Vicon
// Nexus export) and read back: hip and knee flexion at sample i of 100 Hz,
// degrees, one stride of 1.1 s.
#include "core/rotation.hpp"

#include <cmath>

namespace bws::datasets::test {

inline double hip_at(double i) { return 10.0 + 20.0 * std::sin(2 * kPi * i * 0.01 / 1.1); }
inline double knee_at(double i) { return 32.0 + 30.0 * std::sin(2 * kPi * i * 0.01 / 1.1 - 1.0); }

}  // namespace bws::datasets::test
