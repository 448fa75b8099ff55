#include "kinematics/marker_events.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace bws::kinematics {

std::vector<MarkerEvent> zeni_events(const std::vector<MarkerFrame>& frames, const MarkerEventOptions& opt) {
  const long n = static_cast<long>(frames.size());
  if (n < 3) throw Error("marker events: need at least 3 frames, got " + std::to_string(n));
  const double dt = (frames.back().t_s - frames.front().t_s) / static_cast<double>(n - 1);
  for (long i = 1; i < n; ++i) {
    const double step = frames[i].t_s - frames[i - 1].t_s;
    if (!(step > 0.5 * dt && step < 1.5 * dt))
      throw Error("marker events: frame " + std::to_string(i) + " at t = " + std::to_string(frames[i].t_s) +
                  " s breaks the uniform frame rate (step " + std::to_string(step) + " s)");
  }
  const long hd = std::max(1L, std::lround(0.5 * opt.direction_window_s / dt));
  const long he = std::max(1L, std::lround(opt.extremum_half_window_s / dt));
  if (n < 2 * std::max(hd, he) + 3)
    throw Error("marker events: " + std::to_string(n) + " frames are too few for the " +
                std::to_string(opt.direction_window_s) + " s direction window");

  // Horizontal walking direction and heading at each frame (centred, clipped at the ends).
  std::vector<Eigen::Vector2d> dir(n);
  std::vector<double> speed(n), heading(n);
  for (long i = 0; i < n; ++i) {
    const long a = std::max(0L, i - hd), b = std::min(n - 1, i + hd);
    const Eigen::Vector3d d = frames[b].pelvis - frames[a].pelvis;
    const Eigen::Vector2d h(d.x(), d.y());
    speed[i] = h.norm() / (frames[b].t_s - frames[a].t_s);
    dir[i] = h.norm() > 1e-9 ? Eigen::Vector2d(h / h.norm()) : Eigen::Vector2d(1, 0);
    heading[i] = std::atan2(dir[i].y(), dir[i].x());
  }
  auto straight_at = [&](long i) {
    const long a = std::max(0L, i - hd), b = std::min(n - 1, i + hd);
    const double turn = std::remainder(heading[b] - heading[a], 2 * kPi) / (frames[b].t_s - frames[a].t_s);
    return speed[i] >= opt.min_speed_mps && std::abs(deg(turn)) <= opt.max_turn_rate_deg_s;
  };

  std::vector<MarkerEvent> out;
  std::vector<double> sig(n);
  for (Side side : kSides) {
    for (EventKind kind : {EventKind::HeelStrike, EventKind::ToeOff}) {
      // Heel strike: maximum of the heel's forward position; toe-off: the
      // toe's, negated, so both are maxima.
      const double sign = kind == EventKind::HeelStrike ? 1.0 : -1.0;
      for (long i = 0; i < n; ++i) {
        const Eigen::Vector3d& m = kind == EventKind::HeelStrike ? frames[i].heel[index(side)] : frames[i].toe[index(side)];
        const Eigen::Vector3d rel = m - frames[i].pelvis;
        sig[i] = sign * dir[i].dot(Eigen::Vector2d(rel.x(), rel.y()));
      }
      for (long i = he; i + he < n; ++i) {
        bool is_max = true;
        for (long j = i - he; j <= i + he && is_max; ++j) is_max = j == i || (j < i ? sig[j] < sig[i] : sig[j] <= sig[i]);
        if (!is_max) continue;
        const double l = sig[i - 1], m = sig[i], r = sig[i + 1];
        const double den = l - 2 * m + r;
        const double off = std::abs(den) > 1e-300 ? std::clamp(0.5 * (l - r) / den, -0.5, 0.5) : 0.0;
        out.push_back({kind, side, frames[i].t_s + off * dt, straight_at(i)});
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const MarkerEvent& a, const MarkerEvent& b) { return a.t_s < b.t_s; });
  return out;
}

}  // namespace bws::kinematics
