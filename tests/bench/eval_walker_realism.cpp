// eval_walker_realism: compares the virtual walker's mean hip and knee flexion
// curves with a real recording (gaittoolbox S02, Vicon segment orientations).
//
//   eval_walker_realism /work/shared/data/real [speed_mps] [seed]
//
// Both sides are treated the same way: hip and knee flexion from the segment
// orientations through bws::joint_angles, cycles cut at hip-flexion peaks by
// one peak finder, each cycle resampled to 100 points, curves averaged (per
// side and pooled over both sides). Prints Pearson r of the mean curves and the
// relative range-of-motion difference (walker - real) / real. Targets (issue 2):
// r >= 0.95 and |ROM difference| <= 15 % for the pooled hip and knee curves.
// Not a ctest test: it needs ../shared, which a fresh clone does not have.

#include "core/rotation.hpp"
#include "gaittoolbox_trials.hpp"
#include "kinematics/readers.hpp"
#include "subject/walker.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace {

using Curve = std::array<double, 100>;
struct Series {
  std::array<std::vector<double>, 2> hip, knee;  // degrees, index(Side)
};

// Hip-flexion peaks: local maxima above mean + 0.5 sd, at least min_gap samples
// apart (the larger one wins), the rule both data sets go through.
std::vector<size_t> hip_peaks(const std::vector<double>& h, size_t min_gap) {
  double m = 0, v = 0;
  for (double x : h) m += x;
  m /= static_cast<double>(h.size());
  for (double x : h) v += (x - m) * (x - m);
  const double thr = m + 0.5 * std::sqrt(v / static_cast<double>(h.size()));
  std::vector<size_t> out;
  for (size_t i = 1; i + 1 < h.size(); ++i) {
    if (!(h[i] >= h[i - 1] && h[i] > h[i + 1] && h[i] > thr)) continue;
    if (!out.empty() && i - out.back() < min_gap) {
      if (h[i] > h[out.back()]) out.back() = i;
    } else {
      out.push_back(i);
    }
  }
  return out;
}

double interp(const std::vector<double>& y, double x) {
  const auto i = static_cast<size_t>(std::floor(x));
  if (i + 1 >= y.size()) return y.back();
  const double f = x - static_cast<double>(i);
  return y[i] + f * (y[i + 1] - y[i]);
}

// Mean cycle curves of one side: hip and knee cut at that side's hip peaks.
void accumulate(const std::vector<double>& hip, const std::vector<double>& knee, size_t min_gap, Curve& mh, Curve& mk,
                int& n) {
  const auto p = hip_peaks(hip, min_gap);
  for (size_t c = 0; c + 1 < p.size(); ++c) {
    for (int j = 0; j < 100; ++j) {
      const double x = static_cast<double>(p[c]) + (static_cast<double>(p[c + 1] - p[c]) * j) / 99.0;
      mh[j] += interp(hip, x);
      mk[j] += interp(knee, x);
    }
    ++n;
  }
}

void finish(Curve& c, int n) {
  for (double& x : c) x /= n;
}

double pearson(const Curve& a, const Curve& b) {
  double ma = 0, mb = 0;
  for (int i = 0; i < 100; ++i) ma += a[i], mb += b[i];
  ma /= 100, mb /= 100;
  double sab = 0, saa = 0, sbb = 0;
  for (int i = 0; i < 100; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

double rom(const Curve& c) { return *std::max_element(c.begin(), c.end()) - *std::min_element(c.begin(), c.end()); }

void add_angles(Series& s, const std::array<Eigen::Quaterniond, bws::kNumSegments>& q) {
  using namespace bws;
  const Eigen::Matrix3d Rp = q[index(Segment::Pelvis)].toRotationMatrix();
  for (Side side : kSides) {
    const Eigen::Matrix3d Rt = q[index(thigh(side))].toRotationMatrix();
    const Eigen::Matrix3d Rs = q[index(shank(side))].toRotationMatrix();
    s.hip[index(side)].push_back(deg(joint_angles(Joint::Hip, side, Rp.transpose() * Rt).flexion));
    s.knee[index(side)].push_back(deg(joint_angles(Joint::Knee, side, Rt.transpose() * Rs).flexion));
  }
}

struct Means {
  std::array<Curve, 3> hip{}, knee{};  // right, left, pooled
  std::array<int, 3> n{};
};

Means means(const Series& s, size_t min_gap) {
  Means m;
  for (int side = 0; side < 2; ++side) {
    accumulate(s.hip[side], s.knee[side], min_gap, m.hip[side], m.knee[side], m.n[side]);
    accumulate(s.hip[side], s.knee[side], min_gap, m.hip[2], m.knee[2], m.n[2]);
  }
  for (int k = 0; k < 3; ++k) {
    finish(m.hip[k], m.n[k]);
    finish(m.knee[k], m.n[k]);
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help") {
    std::printf("usage: eval_walker_realism REAL_DATA_DIR [speed_mps=1.0] [seed=1]\n"
                "  REAL_DATA_DIR is ../shared/data/real (holds gaittoolbox-S02/)\n");
    return argc < 2 ? 2 : 0;
  }
  const double speed = argc > 2 ? std::atof(argv[2]) : 1.0;
  const uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
  try {
    // Every gaittoolbox trial found, pooled (S02's sample: one).
    Series real;
    std::string trials;
    for (const auto& trial : bws::bench::gaittoolbox_trials(argv[1])) {
      const bws::kinematics::ImuRecording vicon = bws::kinematics::read_gaittoolbox_vicon(trial);
      for (const bws::ImuFrame& f : vicon.frames) add_angles(real, f.q_ws);
      trials += (trials.empty() ? "" : ", ") + trial.name;
    }
    if (trials.empty()) return 0;

    bws::subject::WalkerConfig cfg;
    cfg.speed_mps = speed;
    cfg.stand_s = 3.0;
    bws::subject::VirtualWalker walker(cfg, seed);
    Series sim;
    const int n = static_cast<int>(120.0 * cfg.rate_hz);  // 2 minutes
    for (int i = 0; i < n; ++i) {
      const auto& s = walker.step();
      if (s.t_s >= cfg.stand_s + 2.0 * walker.nominal_stride_time_s()) add_angles(sim, s.q_wb);  // past the start-up
    }
    const size_t gap = 60;  // 0.6 s at 100 Hz: shorter than any stride here, longer than a step
    const Means r = means(real, gap), w = means(sim, gap);
    std::printf("walker: %.2f m/s, seed %llu, %d cycles per side; real: gaittoolbox %s Vicon, %d/%d cycles (R/L)\n",
                speed, static_cast<unsigned long long>(seed), w.n[0], trials.c_str(), r.n[0], r.n[1]);
    std::printf("%-12s %8s %10s %10s %9s\n", "curve", "r", "ROM_real", "ROM_walk", "ROM_diff");
    const char* names[3] = {"right", "left", "pooled"};
    bool pass = true;
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 2; ++j) {
        const Curve& a = j == 0 ? r.hip[k] : r.knee[k];
        const Curve& b = j == 0 ? w.hip[k] : w.knee[k];
        const double c = pearson(a, b), d = (rom(b) - rom(a)) / rom(a);
        std::printf("%-5s %-6s %8.3f %9.1f° %9.1f° %+8.1f%%\n", j == 0 ? "hip" : "knee", names[k], c, rom(a), rom(b),
                    100.0 * d);
        if (k == 2) pass = pass && c >= 0.95 && std::abs(d) <= 0.15;
      }
    }
    std::printf("pooled mean curves every 10 %% of the cycle (cycle starts at the hip-flexion peak):\n");
    for (int j = 0; j < 4; ++j) {
      const Curve& c = j == 0 ? r.hip[2] : j == 1 ? w.hip[2] : j == 2 ? r.knee[2] : w.knee[2];
      std::printf("  %-11s", j == 0 ? "hip real" : j == 1 ? "hip walker" : j == 2 ? "knee real" : "knee walker");
      for (int i = 0; i < 100; i += 10) std::printf(" %6.1f", c[i]);
      std::printf("\n");
    }
    std::printf("pooled targets (r >= 0.95, |ROM diff| <= 15 %%): %s\n", pass ? "met" : "NOT met");
    return pass ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval_walker_realism: %s\n", e.what());
    return 2;
  }
}
