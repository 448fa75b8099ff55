#include "subject/gait_curves.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace bws::subject {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

// Periodic cubic Hermite through the keypoints (phase wraps at 1).
double hermite_periodic(const std::vector<Keypoint>& k, const std::vector<double>& slope, double psi) {
  const int n = static_cast<int>(k.size());
  int i = n - 1;  // segment starting at keypoint i (the last segment wraps to k[0] + 1)
  for (int j = 0; j < n; ++j) {
    if (psi < k[j].phase) { i = j - 1; break; }
  }
  double p0, p1;
  int i0, i1;
  if (i < 0) {  // before the first keypoint: inside the wrap segment
    i0 = n - 1; i1 = 0;
    p0 = k[i0].phase - 1.0; p1 = k[i1].phase;
  } else {
    i0 = i; i1 = (i + 1) % n;
    p0 = k[i0].phase; p1 = i1 == 0 ? k[0].phase + 1.0 : k[i1].phase;
  }
  const double h = p1 - p0;
  const double s = (psi - p0) / h;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * k[i0].value + (s3 - 2 * s2 + s) * h * slope[i0] +
         (-2 * s3 + 3 * s2) * k[i1].value + (s3 - s2) * h * slope[i1];
}

}  // namespace

FourierCurve FourierCurve::from_keypoints(std::initializer_list<Keypoint> points) {
  std::vector<Keypoint> k(points);
  const int n = static_cast<int>(k.size());
  if (n < 3) throw Error("FourierCurve: need at least 3 keypoints, got " + std::to_string(n));
  for (int i = 0; i < n; ++i) {
    if (!(k[i].phase >= 0.0 && k[i].phase < 1.0) || (i > 0 && !(k[i].phase > k[i - 1].phase))) {
      throw Error("FourierCurve: keypoint " + std::to_string(i) + " phase " + std::to_string(k[i].phase) +
                  " is not increasing within [0, 1)");
    }
  }
  std::vector<double> slope(n);
  for (int i = 0; i < n; ++i) {
    if (k[i].slope) { slope[i] = *k[i].slope; continue; }
    const int a = (i + n - 1) % n, b = (i + 1) % n;
    const double pa = k[a].phase - (a > i ? 1.0 : 0.0);
    const double pb = k[b].phase + (b < i ? 1.0 : 0.0);
    slope[i] = (k[b].value - k[a].value) / (pb - pa);
  }
  // DFT of the spline sampled densely; 12 harmonics reproduce it to a fraction
  // of a degree while staying smooth.
  constexpr int kSamples = 1024;
  FourierCurve c;
  for (int j = 0; j < kSamples; ++j) {
    const double psi = static_cast<double>(j) / kSamples;
    const double v = hermite_periodic(k, slope, psi);
    c.a0_ += v / kSamples;
    for (int h = 1; h <= kHarmonics; ++h) {
      c.a_[h - 1] += 2.0 * v * std::cos(kTwoPi * h * psi) / kSamples;
      c.b_[h - 1] += 2.0 * v * std::sin(kTwoPi * h * psi) / kSamples;
    }
  }
  c.update_extrema();
  return c;
}

FourierCurve FourierCurve::cosine(double mean, double amplitude, double peak_phase, int harmonic) {
  BWS_DEMAND(harmonic >= 1 && harmonic <= kHarmonics);
  FourierCurve c;
  c.a0_ = mean;
  c.a_[harmonic - 1] = amplitude * std::cos(kTwoPi * harmonic * peak_phase);
  c.b_[harmonic - 1] = amplitude * std::sin(kTwoPi * harmonic * peak_phase);
  c.update_extrema();
  return c;
}

void FourierCurve::update_extrema() {
  min_ = max_ = (*this)(0.0);
  for (int j = 1; j < 2000; ++j) {
    const double v = (*this)(j / 2000.0);
    min_ = std::min(min_, v);
    max_ = std::max(max_, v);
  }
}

double FourierCurve::operator()(double psi) const {
  // Chebyshev-style recurrence of cos/sin(k x) keeps this to one sin/cos pair.
  const double x = kTwoPi * psi;
  const double c1 = std::cos(x), s1 = std::sin(x);
  double ck = c1, sk = s1, v = a0_;
  for (int h = 0; h < kHarmonics; ++h) {
    v += a_[h] * ck + b_[h] * sk;
    const double cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
  }
  return v;
}

double FourierCurve::derivative(double psi) const {
  const double x = kTwoPi * psi;
  const double c1 = std::cos(x), s1 = std::sin(x);
  double ck = c1, sk = s1, d = 0.0;
  for (int h = 0; h < kHarmonics; ++h) {
    d += kTwoPi * (h + 1) * (b_[h] * ck - a_[h] * sk);
    const double cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
  }
  return d;
}

double stance_warp(double phi, double stance, double target) {
  // integral of 1 + B cos(2 pi (phi - stance/2)) from 0 to stance equals target.
  const double B = kPi * (target - stance) / std::sin(kPi * stance);
  return phi + B / kTwoPi * (std::sin(kTwoPi * (phi - 0.5 * stance)) + std::sin(kPi * stance));
}

double swing_delay_warp(double psi, double delay) {
  constexpr double kStart = 0.45, kWidth = 0.5;
  const double u = (psi - kStart) / kWidth;
  if (u <= 0.0 || u >= 1.0) return psi;
  const double s = std::sin(kPi * u);
  return psi - delay * s * s;
}

double swing_bump(double psi, double start) {
  const double u = (psi - start) / (1.0 - start);
  if (u <= 0.0 || u >= 1.0) return 0.0;
  const double s = std::sin(kPi * u);
  return s * s;
}

const NormativeCurves& NormativeCurves::get() {
  // Keypoints follow the shape of the published normative sagittal curves
  // (Winter 1991; Perry & Burnfield 2010) at a natural walking speed; the exact
  // numbers are this model's own reading, listed in docs/walker.md.
  // Clinical hip flexion is measured against a pelvis that is tilted forward
  // already in quiet standing; the walker's zero is the standing pose (that is
  // what the standing calibration measures), so the clinical curve is shifted
  // by that standing hip flexion. This keeps the thigh's inclination to the
  // vertical -- which sets the CoM height -- physical.
  static const NormativeCurves curves = [] {
    constexpr double kHipStanding = 8.0;  // deg, clinical hip flexion in quiet standing
    NormativeCurves c;
    c.hip_flexion = FourierCurve::from_keypoints({{0.00, 31.8 - kHipStanding, {}},
                                                   {0.05, 30.0 - kHipStanding, {}},
                                                   {0.15, 23.0 - kHipStanding, {}},
                                                   {0.25, 12.0 - kHipStanding, {}},
                                                   {0.35, 1.5 - kHipStanding, {}},
                                                   {0.45, -7.5 - kHipStanding, {}},
                                                   {0.50, -10.0 - kHipStanding, 0.0},
                                                   {0.60, -5.0 - kHipStanding, {}},
                                                   {0.70, 6.0 - kHipStanding, {}},
                                                   {0.80, 19.0 - kHipStanding, {}},
                                                   {0.89, 28.0 - kHipStanding, {}},
                                                   {0.955, 33.0 - kHipStanding, 0.0}});
    c.knee_flexion = FourierCurve::from_keypoints({{0.00, 5.0, {}},
                                                   {0.13, 18.0, 0.0},
                                                   {0.26, 11.0, {}},
                                                   {0.38, 4.0, 0.0},
                                                   {0.47, 9.0, {}},
                                                   {0.535, 19.0, {}},
                                                   {0.60, 37.0, {}},
                                                   {0.70, 56.0, 0.0},
                                                   {0.78, 48.0, {}},
                                                   {0.87, 24.0, {}},
                                                   {0.96, 3.0, 0.0}});
    // Foot pitch to the belt (toe up positive): heel contact, foot flat,
    // heel rise, push-off, swing; it drives the heel and forefoot rockers.
    c.foot_pitch = FourierCurve::from_keypoints({{0.00, 15.0, {}},
                                                 {0.04, 7.0, {}},
                                                 {0.09, 0.0, 0.0},
                                                 {0.33, 0.0, 0.0},
                                                 {0.43, -4.0, {}},
                                                 {0.52, -16.0, {}},
                                                 {0.60, -38.0, {}},
                                                 {0.65, -45.0, 0.0},
                                                 {0.75, -20.0, {}},
                                                 {0.87, 5.0, {}},
                                                 {0.95, 17.0, 0.0}});
    // Small out-of-plane motions (degrees): hip adduction in loading response,
    // abduction in swing; internal hip rotation in stance; slight knee
    // adduction and internal rotation with swing flexion.
    c.hip_adduction = FourierCurve::cosine(1.5, 5.0, 0.20);
    c.hip_rotation = FourierCurve::cosine(0.0, 4.0, 0.35);
    c.knee_adduction = FourierCurve::cosine(0.5, 2.0, 0.72);
    c.knee_rotation = FourierCurve::cosine(0.0, 4.0, 0.72);
    // Pelvis: each leg contributes half; list = own side up in early stance,
    // yaw = own side forward at heel strike, anterior tilt twice per stride.
    c.pelvis_list = FourierCurve::cosine(0.0, 4.0, 0.15);
    c.pelvis_yaw = FourierCurve::cosine(0.0, 4.0, 0.0);
    c.pelvis_tilt = FourierCurve::cosine(0.0, 1.0, 0.05, 2);
    return c;
  }();
  return curves;
}

}  // namespace bws::subject
