#include "datasets/flexion_table.hpp"
#include "core/text.hpp"

#include "core/error.hpp"
#include "core/input_file.hpp"
#include "core/rotation.hpp"
#include "datasets/c3d.hpp"
#include "datasets/csv_table.hpp"
#include "datasets/nexus_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <utility>

namespace bws::datasets {
namespace {

// The q-quantile of the finite values (NaN if there are none).
double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<size_t>(k)];
}

void read_time(const CsvTable& t, FlexionSeries& f) {
  f.t_s = t.numbers(f.time_column);
  require_increasing(t, f.time_column, f.t_s);
}

FlexionSeries from_csv(const std::string& path, Side side) {
  const CsvTable t = read_csv(path);
  FlexionSeries f;
  f.path = path;
  const std::string s(1, side_letter(side));
  if (t.has_column("hip_flexion_deg") && t.has_column("knee_flexion_deg")) {
    f.hip_column = "hip_flexion_deg";
    f.knee_column = "knee_flexion_deg";
  } else if (t.has_column("hip_flexion_" + s + "_deg")) {
    f.hip_column = "hip_flexion_" + s + "_deg";  // `bws kinematics` output
    f.knee_column = "knee_flexion_" + s + "_deg";
  } else {
    throw Error(path + ": needs columns time_s,hip_flexion_deg,knee_flexion_deg (or the `bws kinematics` columns hip_flexion_" +
                s + "_deg,knee_flexion_" + s + "_deg, or an OpenSim .mot with time,hip_flexion_" + s + ",knee_angle_" + s +
                ")");
  }
  f.time_column = "time_s";
  f.notes = t.warnings;
  read_time(t, f);
  f.hip_deg = t.joint_angles_deg(f.hip_column);
  f.knee_deg = t.joint_angles_deg(f.knee_column);
  return f;
}

// Degrees per unit of the table's angles: its inDegrees line, or without one
// (the SIMM layout) what the values say.
double opensim_to_degrees(const OpenSimTable& o, const FlexionSeries& f, std::vector<std::string>& notes) {
  const CsvTable& t = o.table;
  if (const auto k = o.keys.find("inDegrees"); k != o.keys.end()) {
    if (k->second == "yes") return 1.0;
    if (k->second == "no") return kDegPerRad;
    throw Error(t.path + ": inDegrees=" + k->second + ": expected yes or no");
  }
  double largest = 0;
  for (const std::string& c : {f.hip_column, f.knee_column})
    for (double v : t.numbers(c, true))
      if (std::isfinite(v)) largest = std::max(largest, std::abs(v));
  const bool degrees = largest > kPi;
  notes.push_back(t.path + ": no inDegrees line; " + f.hip_column + " and " + f.knee_column + " reach " +
                  formatted("%.3g", largest) + ", so they are read as " +
                  (degrees ? "degrees (radians stay within 3.14)" : "radians (no walking knee stays within 3.14 degrees)"));
  return degrees ? 1.0 : kDegPerRad;
}

FlexionSeries from_opensim(const std::string& path, Side side) {
  const OpenSimTable o = read_opensim_table(path);
  const CsvTable& t = o.table;
  FlexionSeries f;
  f.path = path;
  const std::string s(1, side_letter(side));
  f.notes = t.warnings;
  f.time_column = "time";
  f.hip_column = "hip_flexion_" + s;
  f.knee_column = "knee_angle_" + s;
  for (const std::string& c : {f.time_column, f.hip_column, f.knee_column}) {
    if (t.count(c) == 0) {
      std::string hint;
      if (const auto d = o.keys.find("DataType"); d != o.keys.end() && d->second != "double")
        hint = "; this table holds " + d->second + " data (IMU orientations go through `bws kinematics` first)";
      throw Error(where(path, t.header_line,
                        "an OpenSim table needs columns time, hip_flexion_" + s + " and knee_angle_" + s +
                            "; missing '" + c + "' (names: " + names_summary(t.header) + ")" + hint));
    }
    if (t.count(c) > 1)
      throw Error(where(path, t.header_line, "column '" + c + "' appears " + std::to_string(t.count(c)) + " times"));
  }
  read_time(t, f);
  const double to_degrees = opensim_to_degrees(o, f, f.notes);
  f.hip_deg = t.joint_angles_deg(f.hip_column, to_degrees);
  f.knee_deg = t.joint_angles_deg(f.knee_column, to_degrees);
  const double p5 = quantile(f.knee_deg, 0.05), p95 = quantile(f.knee_deg, 0.95);
  if (p95 < 10.0 && p5 < -20.0) {
    for (double& k : f.knee_deg) k = -k;
    f.notes.push_back(path + ": " + f.knee_column + " lies within " + formatted("%.1f", p5) + ".." + formatted("%.1f", p95) +
                      " deg (5th-95th percentile): flexion negative, as in OpenSim's gait2392 family of models; "
                      "negated to flexion positive");
  }
  return f;
}

// Plug-in Gait's angle outputs, stored as 3D points in degrees: X of
// RHipAngles / RKneeAngles (LHip..., LKnee...) is flexion, positive.
FlexionSeries from_c3d(const std::string& path, Side side) {
  const C3dFile c = read_c3d(path);
  FlexionSeries f;
  f.path = path;
  f.notes = c.warnings;
  const std::string s(1, side == Side::Right ? 'R' : 'L');
  const int hip = c.find(s + "HipAngles"), knee = c.find(s + "KneeAngles");
  if (hip < 0 || knee < 0)
    throw Error(path + ": no Plug-in Gait angles " + s + "HipAngles and " + s + "KneeAngles among its " +
                std::to_string(c.labels.size()) + " points (" + names_summary(c.labels) + ")");
  f.time_column = "frame";
  f.hip_column = c.labels[static_cast<size_t>(hip)] + " X";
  f.knee_column = c.labels[static_cast<size_t>(knee)] + " X";
  for (size_t i = 0; i < c.frames; ++i) {
    f.t_s.push_back(static_cast<double>(c.first_frame - 1 + static_cast<long>(i)) / c.rate_hz);
    for (const auto& [point, column, out] : {std::tuple{hip, &f.hip_column, &f.hip_deg}, std::tuple{knee, &f.knee_column, &f.knee_deg}}) {
      const double v = c.at(i, static_cast<size_t>(point), 0);
      if (std::abs(v) > 180.0)  // NaN (a frame the point was not seen) passes
        throw Error(path + ": frame " + std::to_string(c.first_frame + static_cast<long>(i)) + ": " + *column + " = " +
                    formatted("%g", v) + " is not a joint angle in degrees (outside -180..180)");
      out->push_back(v);
    }
  }
  return f;
}

// The same outputs in a Vicon Nexus text export's Model Outputs section:
// column X of RHipAngles / RKneeAngles, in the unit its units line gives.
FlexionSeries from_nexus(const std::string& path, Side side) {
  const std::string s(1, side == Side::Right ? 'R' : 'L');
  const NexusSelection wanted{"Model Outputs", {s + "HipAngles", s + "KneeAngles"}};
  const NexusExport x = read_nexus_export(path, &wanted);
  const NexusSection& m =
      x.section("Model Outputs", "the joint angles are Plug-in Gait's model outputs (export them with the trial)");
  FlexionSeries f;
  f.path = path;
  f.notes = x.warnings;
  const int hip = m.find(s + "HipAngles"), knee = m.find(s + "KneeAngles");
  if (hip < 0 || knee < 0) {
    std::vector<std::string> labels;
    for (const NexusOutput& o : m.outputs) labels.push_back(o.label);
    throw Error(where(path, m.line + 2, "no Plug-in Gait angles " + s + "HipAngles and " + s + "KneeAngles among its " +
                                             std::to_string(labels.size()) + " model outputs (" + names_summary(labels) + ")"));
  }
  f.time_column = "Frame";
  f.t_s = m.times_s();
  for (const auto& [index, column, out] : {std::tuple{hip, &f.hip_column, &f.hip_deg}, std::tuple{knee, &f.knee_column, &f.knee_deg}}) {
    const size_t i = static_cast<size_t>(index);
    *column = m.column(i, "X");
    const std::string unit = m.unit(i, "X");
    double to_degrees = 1.0;
    if (unit == "rad") to_degrees = kDegPerRad;
    else if (unit.empty()) f.notes.push_back(path + ": no units line; " + *column + " read as degrees (Plug-in Gait's unit)");
    else if (unit != "deg")
      throw Error(where(path, m.table.header_line + 1, *column + " is in '" + excerpt(unit) + "', not deg or rad"));
    *out = m.table.joint_angles_deg(*column, to_degrees);
  }
  return f;
}

}  // namespace

FlexionSeries read_flexion(const std::string& path, Side side) {
  require_regular_file(path, path);  // before the format sniffing opens it (a FIFO would block)
  FlexionSeries f = has_c3d_extension(path) ? from_c3d(path, side)
                    : is_opensim_table(path)   ? from_opensim(path, side)
                    : is_nexus_export(path)    ? from_nexus(path, side)
                                               : from_csv(path, side);
  if (f.t_s.size() < 2) throw Error(path + ": needs at least two samples");
  // A side without any angle is a recording of the other leg (bws kinematics
  // leaves an unworn leg's fields empty), not a walk without cycles.
  const auto no_value = [](const std::vector<double>& v) {
    return std::none_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  for (const auto& [values, column] : {std::pair{&f.hip_deg, &f.hip_column}, std::pair{&f.knee_deg, &f.knee_column}})
    if (no_value(*values))
      throw Error(path + ": column '" + *column + "' has no angle in any of its " + std::to_string(f.t_s.size()) +
                  " rows: side " + side_letter(side) + " was not recorded (a recording of the other leg only?); " +
                  "--side chooses the side");
  return f;
}

}  // namespace bws::datasets
