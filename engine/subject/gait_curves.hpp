#pragma once
// Normative gait curves as smooth periodic functions of phase, and the phase
// warps that reshape them (stance duration, delayed knee).
//
// A curve is written down as keypoints (phase, value, optional slope) read off
// published normal-gait shapes, joined by a periodic cubic Hermite spline, and
// then stored as a truncated Fourier series. The Fourier form is what gets
// evaluated: it is smooth to every order, so angles and angular velocities stay
// continuous across cycle boundaries, and its derivative is exact.
//
// Phase convention: psi in [0, 1), 0 = heel strike of that leg, normative toe-off
// at kNormativeToeOff.

#include <array>
#include <initializer_list>
#include <optional>

namespace bws::subject {

inline constexpr double kNormativeToeOff = 0.62;

struct Keypoint {
  double phase;                 // [0, 1)
  double value;                 // curve units (degrees here)
  std::optional<double> slope;  // d value / d phase; absent: Catmull-Rom estimate
};

class FourierCurve {
 public:
  static constexpr int kHarmonics = 12;

  FourierCurve() = default;
  // Throws bws::Error if fewer than 3 keypoints or phases not strictly increasing in [0, 1).
  static FourierCurve from_keypoints(std::initializer_list<Keypoint> points);
  static FourierCurve cosine(double mean, double amplitude, double peak_phase, int harmonic = 1);

  double operator()(double psi) const;
  double derivative(double psi) const;  // d/dpsi
  double mean() const { return a0_; }
  double min() const { return min_; }
  double max() const { return max_; }

 private:
  void update_extrema();
  double a0_ = 0.0;
  std::array<double, kHarmonics> a_{};  // cos(2 pi k psi)
  std::array<double, kHarmonics> b_{};  // sin(2 pi k psi)
  double min_ = 0.0, max_ = 0.0;
};

// Smooth monotone warp of [0,1) onto itself with w(0)=0, w(stance)=target,
// w(1)=1 and a rate 1 + B cos(2 pi (phi - stance/2)) that is periodic, so the
// warped curve stays smooth across heel strike. Valid for |target - stance| < 0.3.
double stance_warp(double phi, double stance, double target = kNormativeToeOff);

// Delays the swing part of a curve by up to `delay` (phase units) with a sin^2
// bump over [0.45, 0.95]: used for the hemiplegic knee's late, slow swing flexion.
double swing_delay_warp(double psi, double delay);

// sin^2 bump over the swing part of the cycle [start, 1), 0 elsewhere, C1.
double swing_bump(double psi, double start);

inline double smoothstep(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * (3.0 - 2.0 * x);
}

// The walker's normative curves (degrees, walker convention: zero = standing
// pose). Built once; see docs/walker.md for the keypoints and their sources.
struct NormativeCurves {
  FourierCurve hip_flexion, knee_flexion, hip_adduction, hip_rotation, knee_adduction,
      knee_rotation, foot_pitch;
  FourierCurve pelvis_list, pelvis_yaw, pelvis_tilt;  // per-leg contributions
  static const NormativeCurves& get();
};

}  // namespace bws::subject
