#include "kinematics/recording.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <string>
#include <cmath>
#include <cstdio>

namespace bws::kinematics {

std::vector<Segment> worn_segments(const SensorSet& worn) {
  std::vector<Segment> out;
  for (Segment s : kSegments)
    if (worn[index(s)]) out.push_back(s);
  return out;
}

SensorSet worn_sensors(const SensorSet& has, const std::array<std::string, kNumSegments>& names,
                       const std::string& source, long line) {
  const std::string pelvis = names[index(Segment::Pelvis)];
  if (!has[index(Segment::Pelvis)])
    throw Error(where(source, line, "missing " + pelvis + ": the waist (pelvis) sensor is needed for the hip angles"));
  for (Side side : kSides) {
    const int th = index(thigh(side)), sh = index(shank(side));
    if (has[th] != has[sh])
      throw Error(where(source, line, "missing " + names[has[th] ? sh : th] + " (" + names[has[th] ? th : sh] +
                                          " is there): a leg needs both its thigh and its shank sensor, or neither "
                                          "for a recording of the other leg only"));
  }
  if (!leg_worn(has, Side::Right) && !leg_worn(has, Side::Left))
    throw Error(where(source, line, "missing " + names[index(Segment::ThighR)] + " and " + names[index(Segment::ShankR)] +
                                        " (or " + names[index(Segment::ThighL)] + " and " + names[index(Segment::ShankL)] +
                                        "): no leg's sensors, so no joint angle"));
  return has;
}

bool accept_quaternion(Eigen::Quaterniond& q, const std::string& source, long line, Segment seg,
                       std::vector<std::string>& warnings) {
  const double n = q.coeffs().norm();
  if (!std::isfinite(n)) {
    warnings.push_back(where(source, line, std::string("sensor ") + segment_name(seg) +
                                               ": quaternion is not a number; sample flagged"));
    return false;
  }
  if (std::abs(n - 1.0) > kUnitNormTolerance) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", n);
    warnings.push_back(where(source, line, std::string("sensor ") + segment_name(seg) +
                                               ": quaternion is not unit (norm " + buf +
                                               "); sample flagged"));
    return false;
  }
  q.normalize();
  return true;
}

void check_timing(ImuRecording& rec, FramesNeeded needed) {
  const size_t n = rec.frames.size();
  if (n == 0) throw Error(where(rec.source, 0, "no data rows (empty or header-only file)"));
  if (n == 1 && needed == FramesNeeded::AtLeastOne) {
    if (!std::isfinite(rec.frames[0].t_s)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "time %g is not a finite number of seconds", rec.frames[0].t_s);
      throw Error(where(rec.source, rec.line[0], buf));
    }
    return;
  }
  if (n < 2) throw Error(where(rec.source, rec.line[0], "only one data row; need at least two"));
  // A NaN time passes every ordering test (NaN < t is false) and an infinite
  // one turns the gap count into an overflow: refuse both where they are.
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(rec.frames[i].t_s)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "time %g is not a finite number of seconds", rec.frames[i].t_s);
      throw Error(where(rec.source, rec.line[i], buf));
    }
  std::vector<double> dts;
  dts.reserve(n - 1);
  for (size_t i = 1; i < n; ++i) {
    const double dt = rec.frames[i].t_s - rec.frames[i - 1].t_s;
    if (dt < 0) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "time goes backwards (%.6g s after %.6g s)", rec.frames[i].t_s,
                    rec.frames[i - 1].t_s);
      throw Error(where(rec.source, rec.line[i], buf));
    }
    if (dt > 0) dts.push_back(dt);
  }
  if (dts.empty()) throw Error(where(rec.source, rec.line[0], "all timestamps are equal"));
  std::nth_element(dts.begin(), dts.begin() + dts.size() / 2, dts.end());
  const double step = dts[dts.size() / 2];
  rec.rate_hz = 1.0 / step;
  for (size_t i = 1; i < n; ++i) {
    const double dt = rec.frames[i].t_s - rec.frames[i - 1].t_s;
    char buf[128];
    if (dt < 0.5 * step) {
      // A repeated row carries no new information and would give a zero time
      // step downstream; keep the row (output is one row per input) but flag it.
      std::snprintf(buf, sizeof buf, "duplicated sample at t = %.6g s; row flagged", rec.frames[i].t_s);
      rec.warnings.push_back(where(rec.source, rec.line[i], buf));
      rec.frames[i].valid.fill(false);
    } else if (dt > 1.5 * step) {
      const long missing = std::lround(dt / step) - 1;
      std::snprintf(buf, sizeof buf, "%ld dropped sample(s) between t = %.6g s and %.6g s", missing,
                    rec.frames[i - 1].t_s, rec.frames[i].t_s);
      rec.warnings.push_back(where(rec.source, rec.line[i], buf));
    }
  }
}

}  // namespace bws::kinematics
