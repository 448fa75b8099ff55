#include "kinematics/segmentation.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace bws::kinematics {

const char* event_name(EventKind k) {
  switch (k) {
    case EventKind::HeelStrike: return "heel_strike";
    case EventKind::ToeOff: return "toe_off";
    case EventKind::HipPeak: return "hip_peak";
  }
  return "?";
}

namespace {

// Vertex offset (in samples, within [-0.5, 0.5]) of the parabola through
// (-1, l), (0, m), (1, r).
double parabola_offset(double l, double m, double r) {
  const double den = l - 2.0 * m + r;
  if (std::abs(den) < 1e-300) return 0.0;
  return std::clamp(0.5 * (l - r) / den, -0.5, 0.5);
}

}  // namespace

GaitSegmenter::GaitSegmenter(double rate_hz, const SegmenterOptions& opt) : dt_(1.0 / rate_hz), opt_(opt) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) throw Error("gait segmenter: sample rate must be positive");
  const int M = opt_.smooth_half_width;
  if (M < 1 || 2 * M + 1 > kSmoothCap)
    throw Error("gait segmenter: smooth_half_width must be 1.." + std::to_string((kSmoothCap - 1) / 2));
  // Quadratic Savitzky-Golay coefficients for the centre value, and the
  // least-squares slope (the quadratic term does not change the centre slope).
  const double den = (2.0 * M - 1) * (2.0 * M + 1) * (2.0 * M + 3);
  double sum_i2 = 0;
  for (int i = -M; i <= M; ++i) sum_i2 += double(i) * i;
  for (int i = -M; i <= M; ++i) {
    c_smooth_[i + M] = 3.0 * (3.0 * M * M + 3.0 * M - 1.0 - 5.0 * i * i) / den;
    c_slope_[i + M] = i / (sum_i2 * dt_);
  }
}

void GaitSegmenter::push(const AngleSample& s) {
  n_events_ = 0;
  n_cycles_ = 0;
  for (Side side : kSides) process_side(side, s);
}

void GaitSegmenter::process_side(Side side, const AngleSample& s) {
  SideState& st = side_[index(side)];
  const int k = index(side);
  const bool joint_ok = s.hip_valid[k] && s.knee_valid[k];
  if (s.hip_valid[k]) {
    st.hip = s.angles.hip[k];
    st.have_hip = true;
  }
  if (s.knee_valid[k]) st.knee = s.angles.knee[k];
  const int sh = index(shank(side));
  if (s.segment_valid[sh]) {
    if (st.have_shank) {
      // Sagittal (segment x) component of the body-frame rotation since the
      // last valid sample: what a shank gyroscope's medio-lateral axis sees.
      Eigen::Quaterniond d = st.last_shank.conjugate() * s.q_wb[sh];
      if (d.w() < 0) d.coeffs() = -d.coeffs();
      st.shank_angle += 2.0 * std::atan2(d.x(), d.w());
    }
    st.last_shank = s.q_wb[sh];
    st.have_shank = true;
  }
  if (!st.have_hip) return;  // nothing to hold yet
  if (!joint_ok) ++st.invalid_since_peak;

  // Raw sample for cycle resampling (skip non-increasing times: duplicates).
  if (st.raw_n == 0 || s.t_s > st.raw[(st.raw_n - 1) % kRawCap].t) {
    st.raw[st.raw_n % kRawCap] = {s.t_s, st.hip, st.knee, joint_ok};
    ++st.raw_n;
  }

  const int M = opt_.smooth_half_width, W = 2 * M + 1;
  const long slot = st.n % kSmoothCap;
  st.st[slot] = s.t_s;
  st.sh[slot] = st.hip.flexion;
  st.ss[slot] = st.shank_angle;
  ++st.n;
  if (st.n < W) return;
  double h = 0, w = 0;
  for (int i = 0; i < W; ++i) {
    const long j = (st.n - W + i) % kSmoothCap;
    h += c_smooth_[i] * st.sh[j];
    w += c_slope_[i] * st.ss[j];
  }
  on_smoothed(side, st.st[(st.n - 1 - M) % kSmoothCap], h, w);
}

void GaitSegmenter::on_smoothed(Side side, double t, double h, double w) {
  SideState& st = side_[index(side)];

  // --- hip-flexion peak with hysteresis.
  const double rise = std::max(opt_.min_rise_rad, opt_.rise_fraction * st.range);
  const double drop = std::max(opt_.min_drop_rad, opt_.drop_fraction * st.range);
  if (st.right_pending) {
    st.y_right = h;
    st.right_pending = false;
  }
  if (!st.seek_max) {
    if (h < st.ext_val) st.ext_val = h;
    if (h - st.ext_val >= rise) {
      st.trough = st.ext_val;
      st.seek_max = true;
      st.ext_val = h;
      st.ext_t = t;
      st.y_left = st.last_h;
      st.right_pending = true;
    }
  } else if (h > st.ext_val) {
    st.ext_val = h;
    st.ext_t = t;
    st.y_left = st.last_h;
    st.right_pending = true;
  } else if (h < st.ext_val - drop && !st.right_pending) {
    const double t_peak = st.ext_t + parabola_offset(st.y_left, st.ext_val, st.y_right) * dt_;
    st.seek_max = false;
    st.range = st.ext_val - st.trough;
    st.ext_val = h;
    if (t_peak - st.last_peak_t >= opt_.refractory_s) {
      const double prev = st.last_peak_t;
      st.last_peak_t = t_peak;
      ++st.peaks;
      emit_event(EventKind::HipPeak, side, t_peak);
      if (st.peaks >= 2) emit_cycle(side, prev, t_peak);
      st.invalid_since_peak = 0;
    }
  }
  st.last_h = h;

  // --- heel strike / toe-off from the shank's sagittal angular velocity.
  st.rt[st.rn % kRecentCap] = t;
  st.rw[st.rn % kRecentCap] = w;
  ++st.rn;
  const double swing_thr = std::max(opt_.min_swing_rate_rad_s, opt_.swing_fraction * st.last_swing_peak);
  switch (st.foot) {
    case SideState::Foot::Stance:
      if (w > swing_thr) {
        // Toe-off: the deepest minimum shortly before swing onset, after the
        // last heel strike's loading response.
        const double after = st.n_hs > 0 ? st.hs_t[(st.n_hs - 1) % 3] + 0.1 : -1e300;
        double best = std::numeric_limits<double>::infinity();
        long bi = -1;
        for (long i = st.rn - 2; i >= 1 && i >= st.rn - kRecentCap + 1; --i) {
          const double ti = st.rt[i % kRecentCap];
          if (ti < t - opt_.to_search_s || ti <= after) break;
          if (st.rw[i % kRecentCap] < best) {
            best = st.rw[i % kRecentCap];
            bi = i;
          }
        }
        if (bi >= 1 && best < 0) {
          const double l = st.rw[(bi - 1) % kRecentCap], r = st.rw[(bi + 1) % kRecentCap];
          const double t_min = st.rt[bi % kRecentCap] + parabola_offset(l, best, r) * dt_;
          // The first upward zero crossing after the minimum; swing onset lies
          // above zero, so it is in the buffer already.
          double t_up = t_min;
          for (long i = bi + 1; i < st.rn; ++i) {
            const double w0 = st.rw[(i - 1) % kRecentCap], w1 = st.rw[i % kRecentCap];
            if (w0 < 0 && w1 >= 0) {
              const double t1 = st.rt[i % kRecentCap];
              t_up = t1 - (t1 - st.rt[(i - 1) % kRecentCap]) * w1 / (w1 - w0);
              break;
            }
          }
          const double t_to = t_min + opt_.to_fraction * (t_up - t_min);
          st.to_t[st.n_to % 3] = t_to;
          ++st.n_to;
          emit_event(EventKind::ToeOff, side, t_to);
        }
        st.foot = SideState::Foot::Swing;
        st.swing_peak = w;
      }
      break;
    case SideState::Foot::Swing:
      st.swing_peak = std::max(st.swing_peak, w);
      if (w < 0) {
        st.w_zero_t = t - dt_ * w / (w - st.last_w);  // downward zero crossing
        st.foot = SideState::Foot::SeekHs;
        st.w_min = w;
        st.w_min_t = t;
        st.w_left = st.last_w;
        st.w_right_pending = true;
      }
      break;
    case SideState::Foot::SeekHs:
      if (st.w_right_pending) {
        st.w_right = w;
        st.w_right_pending = false;
      }
      if (w < st.w_min) {
        st.w_min = w;
        st.w_min_t = t;
        st.w_left = st.last_w;
        st.w_right_pending = true;
      } else if (w > st.w_min + opt_.hs_rise_rad_s && !st.w_right_pending) {
        const double t_min = st.w_min_t + parabola_offset(st.w_left, st.w_min, st.w_right) * dt_;
        const double t_hs = st.w_zero_t + opt_.hs_fraction * (t_min - st.w_zero_t);
        st.hs_t[st.n_hs % 3] = t_hs;
        ++st.n_hs;
        emit_event(EventKind::HeelStrike, side, t_hs);
        st.last_swing_peak = st.swing_peak;
        st.foot = SideState::Foot::Stance;
      }
      break;
  }
  st.last_w = w;
}

void GaitSegmenter::emit_event(EventKind kind, Side side, double t) {
  if (n_events_ >= kMaxEventsPerPush) return;  // cannot happen: at most 3 per side per push
  const SideState& st = side_[index(side)];
  // Cycle index at the event time: peaks confirmed so far, minus the latest
  // one if the event precedes it (events are confirmed with some delay).
  int cycle = st.peaks - 1;
  if (kind != EventKind::HipPeak && st.peaks > 0 && t < st.last_peak_t) --cycle;
  events_[n_events_++] = {kind, side, t, cycle};
}

void GaitSegmenter::emit_cycle(Side side, double t0, double t1) {
  SideState& st = side_[index(side)];
  if (t1 - t0 > opt_.max_cycle_s) return;
  const long oldest = std::max(0L, st.raw_n - kRawCap);
  if (st.raw_n - oldest < 2 || st.raw[oldest % kRawCap].t > t0) return;  // not held any more
  GaitCycle& c = cycles_[n_cycles_++];
  c.side = side;
  c.index = st.peaks - 2;
  c.t_start_s = t0;
  c.t_end_s = t1;
  c.duration_s = t1 - t0;
  c.n_invalid_samples = st.invalid_since_peak;
  long j = oldest;
  for (int p = 0; p < kCyclePoints; ++p) {
    const double t = t0 + (t1 - t0) * p / kCyclePoints;
    while (j + 2 < st.raw_n && st.raw[(j + 1) % kRawCap].t <= t) ++j;
    const Raw& a = st.raw[j % kRawCap];
    const Raw& b = st.raw[(j + 1) % kRawCap];
    const double u = std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0);
    auto lerp = [u](double x, double y) { return x + u * (y - x); };
    c.hip_flexion[p] = lerp(a.hip.flexion, b.hip.flexion);
    c.hip_adduction[p] = lerp(a.hip.adduction, b.hip.adduction);
    c.hip_rotation[p] = lerp(a.hip.rotation, b.hip.rotation);
    c.knee_flexion[p] = lerp(a.knee.flexion, b.knee.flexion);
    c.knee_adduction[p] = lerp(a.knee.adduction, b.knee.adduction);
    c.knee_rotation[p] = lerp(a.knee.rotation, b.knee.rotation);
  }
  const auto [hmin, hmax] = std::minmax_element(c.hip_flexion.begin(), c.hip_flexion.end());
  const auto [kmin, kmax] = std::minmax_element(c.knee_flexion.begin(), c.knee_flexion.end());
  c.hip_rom_rad = *hmax - *hmin;
  c.knee_rom_rad = *kmax - *kmin;
  c.stance_pct = std::numeric_limits<double>::quiet_NaN();
  if (st.n_hs >= 2) {
    const double hs_b = st.hs_t[(st.n_hs - 1) % 3], hs_a = st.hs_t[(st.n_hs - 2) % 3];
    for (int i = 0; i < std::min(st.n_to, 3); ++i) {
      const double to = st.to_t[i];
      if (to > hs_a && to < hs_b) c.stance_pct = 100.0 * (to - hs_a) / (hs_b - hs_a);
    }
  }
}

SegmentationResult segment_offline(const std::vector<AngleSample>& samples, double rate_hz,
                                   const SegmenterOptions& opt) {
  SegmentationResult r;
  auto seg = std::make_unique<GaitSegmenter>(rate_hz, opt);
  for (const auto& s : samples) {
    seg->push(s);
    for (int i = 0; i < seg->n_events(); ++i) r.events.push_back(seg->event(i));
    for (int i = 0; i < seg->n_cycles(); ++i) r.cycles.push_back(seg->cycle(i));
  }
  return r;
}

}  // namespace bws::kinematics
