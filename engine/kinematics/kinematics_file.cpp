#include "kinematics/kinematics_file.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"
#include "kinematics/readers.hpp"

#include <algorithm>
#include <cstdio>

namespace bws::kinematics {

namespace {
// Calibration and the window search fail on a recording shorter than it
// should be; when one sensor's file is what shortened it, the message says so.
KinematicsResult process_recording_as_read(const ImuRecording& rec, const KinematicsOptions& opt,
                                           const ImuRecording* standing);

KinematicsResult process_with_span_limits(const ImuRecording& rec, const KinematicsOptions& opt,
                                          const ImuRecording* standing) {
  try {
    return process_recording_as_read(rec, opt, standing);
  } catch (const Error& e) {
    std::vector<std::string> limits = rec.span_limits;
    if (standing != nullptr) limits.insert(limits.end(), standing->span_limits.begin(), standing->span_limits.end());
    if (limits.empty()) throw;
    std::string m = e.what();
    for (const std::string& l : limits) m += "; " + l;
    if (dynamic_cast<const NoCalibrationWindow*>(&e) != nullptr) throw NoCalibrationWindow(m);
    throw Error(m);
  }
}
}  // namespace

KinematicsResult process_recording(const ImuRecording& rec, const KinematicsOptions& opt) {
  return process_with_span_limits(rec, opt, nullptr);
}

KinematicsResult process_recording(const ImuRecording& rec, const KinematicsOptions& opt,
                                   const ImuRecording& standing) {
  return process_with_span_limits(rec, opt, &standing);
}

namespace {
// The standing window: as given, else the first still stretch, else (only a
// separate standing file, which is all standing pose) the whole file.
TimeWindow standing_window(const ImuRecording& cal, const SensorSet& worn, bool separate, const KinematicsOptions& opt,
                           KinematicsResult& r, CalibrationOptions& copt) {
  if (opt.calibration_window) return *opt.calibration_window;
  const auto found = find_still_window(cal.frames, opt.auto_window_min_s, opt.auto_window_max_rate_rad_s, worn);
  if (found) {
    r.window_found_automatically = true;
    return *found;
  }
  const double span = cal.frames.back().t_s - cal.frames.front().t_s;
  if (separate && span < opt.auto_window_min_s) {
    // A placement pose or a short static trial: every frame of it, its
    // stillness still checked by the calibration (one frame cannot be).
    r.window_is_whole_standing_file = true;
    copt.min_duration_s = 0.0;
    const double step = cal.rate_hz > 0 ? 1.0 / cal.rate_hz : 1e-3;
    return TimeWindow{cal.frames.front().t_s, cal.frames.back().t_s + 0.5 * step};
  }
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "no calibration window: no %.3g s stretch in which every sensor turns slower than %.3g rad/s",
                opt.auto_window_min_s, opt.auto_window_max_rate_rad_s);
  throw NoCalibrationWindow(where(cal.source, 0, buf));
}

KinematicsResult process_recording_as_read(const ImuRecording& rec, const KinematicsOptions& opt,
                                           const ImuRecording* standing) {
  KinematicsResult r;
  r.warnings = rec.warnings;
  r.warnings.insert(r.warnings.end(), rec.span_limits.begin(), rec.span_limits.end());
  const ImuRecording& cal = standing != nullptr ? *standing : rec;
  if (standing != nullptr) {
    r.warnings.insert(r.warnings.end(), standing->warnings.begin(), standing->warnings.end());
    r.warnings.insert(r.warnings.end(), standing->span_limits.begin(), standing->span_limits.end());
  }
  r.calibration_source = cal.source;
  // The walk's sensors are the ones calibrated; a standing recording may hold more.
  const SensorSet& worn = rec.worn;
  for (Segment s : worn_segments(worn))
    if (!cal.worn[index(s)])
      throw Error(cal.source + ": the standing recording has no " + segment_name(s) + " sensor, which " + rec.source +
                  " holds; calibration needs each sensor's standing pose");
  for (Side side : kSides)
    if (!leg_worn(worn, side))
      r.warnings.push_back(rec.source + ": a recording of the " + side_word(side == Side::Right ? Side::Left : Side::Right) +
                           " leg only (no " + segment_name(thigh(side)) + " or " + segment_name(shank(side)) +
                           " sensor): the " + side_word(side) + " leg's angles stay empty");
  CalibrationOptions copt = opt.calibration;
  const TimeWindow win = standing_window(cal, worn, standing != nullptr, opt, r, copt);
  // The walking: what follows the standing window, or all of a recording
  // whose standing pose is in another file.
  const double walk_end = rec.frames.back().t_s + 1.0;
  const TimeWindow walking{standing != nullptr ? rec.frames.front().t_s : win.t1, walk_end};
  std::optional<double> heading;
  r.heading_source = "pelvis sensor mounting";
  if (opt.heading_from_walking && rec.frames.back().t_s > walking.t0 + 2.0) {
    try {
      heading = heading_from_walking(cal.frames, win, rec.frames, walking, worn);
      r.heading_source = "walking direction";
    } catch (const Error& e) {
      r.warnings.push_back(std::string("heading from the pelvis sensor mounting: ") + e.what());
    }
  }
  r.calibration = calibrate_static(cal.frames, win, opt.nominal, copt, heading, cal.source, worn);
  for (const auto& w : r.calibration.warnings) r.warnings.push_back(cal.source + ": " + w);
  if (r.window_is_whole_standing_file && cal.frames.size() == 1)
    r.warnings.push_back(cal.source + ": the standing pose is one frame: whether the subject stood still cannot be checked");
  std::array<Eigen::Quaterniond, kNumSegments> q_sb = r.calibration.q_sb;
  if (opt.functional_calibration) {
    r.functional = calibrate_functional(rec.frames, walking, q_sb, {}, worn);
    q_sb = r.functional->q_sb;
  }
  const JointAngleEstimator est(q_sb);
  r.samples.resize(rec.frames.size());
  for (size_t i = 0; i < rec.frames.size(); ++i) est.compute(rec.frames[i], r.samples[i]);
  r.segmentation = segment_offline(r.samples, rec.rate_hz, opt.segmenter);
  return r;
}
}  // namespace

void write_angles_csv(const std::string& path, const KinematicsResult& r) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error(where(path, 0, "cannot open for writing"));
  std::fputs("time_s,hip_flexion_r_deg,knee_flexion_r_deg,hip_flexion_l_deg,knee_flexion_l_deg,cycle_r,cycle_l", f);
  for (Side side : kSides) {
    const char c = side_letter(side);
    std::fprintf(f, ",hip_adduction_%c_deg,hip_rotation_%c_deg,knee_adduction_%c_deg,knee_rotation_%c_deg", c, c, c, c);
  }
  std::fputs(",events\n", f);
  // Hip-peak times per side, in order, to give each row its cycle index.
  std::array<std::vector<double>, 2> peaks;
  std::vector<GaitEventRecord> events = r.segmentation.events;
  std::stable_sort(events.begin(), events.end(),
                   [](const GaitEventRecord& a, const GaitEventRecord& b) { return a.t_s < b.t_s; });
  for (const auto& e : events)
    if (e.kind == EventKind::HipPeak) peaks[index(e.side)].push_back(e.t_s);
  std::array<size_t, 2> next_peak{0, 0};
  size_t next_event = 0;
  auto field = [f](bool ok, double v) {
    if (ok) std::fprintf(f, ",%.4f", deg(v));
    else std::fputc(',', f);
  };
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const AngleSample& s = r.samples[i];
    std::fprintf(f, "%.6f", s.t_s);
    for (Side side : kSides) {
      field(s.hip_valid[index(side)], s.angles.hip[index(side)].flexion);
      field(s.knee_valid[index(side)], s.angles.knee[index(side)].flexion);
    }
    for (Side side : kSides) {
      auto& k = next_peak[index(side)];
      while (k < peaks[index(side)].size() && peaks[index(side)][k] <= s.t_s) ++k;
      std::fprintf(f, ",%d", static_cast<int>(k) - 1);
    }
    for (Side side : kSides) {
      const int k = index(side);
      field(s.hip_valid[k], s.angles.hip[k].adduction);
      field(s.hip_valid[k], s.angles.hip[k].rotation);
      field(s.knee_valid[k], s.angles.knee[k].adduction);
      field(s.knee_valid[k], s.angles.knee[k].rotation);
    }
    std::fputc(',', f);
    const double t_next = i + 1 < r.samples.size() ? r.samples[i + 1].t_s : 1e300;
    bool first = true;
    while (next_event < events.size() && events[next_event].t_s < t_next) {
      const auto& e = events[next_event++];
      if (e.t_s < s.t_s && i > 0) continue;  // belongs to an earlier row (equal-time duplicates)
      std::fprintf(f, "%s%s_%c", first ? "" : ";", event_name(e.kind), side_letter(e.side));
      first = false;
    }
    std::fputc('\n', f);
  }
  if (std::fclose(f) != 0) throw Error(where(path, 0, "write failed"));
}

KinematicsResult run_kinematics_file(const std::string& in_path, const std::string& out_csv,
                                     const KinematicsOptions& opt) {
  const ImuRecording rec = read_imu_file(in_path);
  KinematicsResult r = process_recording(rec, opt);
  write_angles_csv(out_csv, r);
  return r;
}

}  // namespace bws::kinematics
