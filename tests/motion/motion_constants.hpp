#pragma once
// Constants the motion tests share (one binary, one definition each).

namespace bws::motion::test {

inline constexpr double kDt = 0.001;  // the reference lift's control period [s] (1 kHz)
inline constexpr double kPi = 3.14159265358979323846;

}  // namespace bws::motion::test
