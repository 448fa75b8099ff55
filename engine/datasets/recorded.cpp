#include "datasets/recorded.hpp"
#include "core/strict_json.hpp"
#include "core/input_file.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"
#include "core/version.hpp"
#include "datasets/c3d.hpp"
#include "datasets/csv_table.hpp"
#include "datasets/flexion_table.hpp"
#include "datasets/nexus_export.hpp"
#include "datasets/pairing.hpp"
#include "kinematics/angles.hpp"
#include "kinematics/readers.hpp"

#include <iterator>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace bws::datasets {
namespace {

using estimation::Dataset;
using estimation::SubjectProfile;
using nlohmann::json;

// The walker's default leg length / height (Winter's thigh + shank + ankle
// height proportions, 0.245 + 0.246 + 0.039 = 0.530).
constexpr double kWinterLegRatio = 0.530;

double median(std::vector<double> v) {
  BWS_DEMAND(!v.empty());
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(m), v.end());
  return v[m];
}

void require_pairs(const Dataset& d, const std::string& source) {
  if (d.pairs.empty())
    throw Error(source + ": no usable pair of consecutive gait cycles (need at least two adjacent cycles on the "
                         "chosen side inside the reference's time span)");
}

// Angles of one side from two flexion columns; valid where both are present.
struct SideAngles {
  std::vector<LegAngles> angles;
  std::vector<bool> valid;
};
SideAngles side_angles(const std::vector<double>& hip_deg, const std::vector<double>& knee_deg, Side side) {
  SideAngles out;
  out.angles.resize(hip_deg.size());
  out.valid.resize(hip_deg.size());
  for (size_t i = 0; i < hip_deg.size(); ++i) {
    const bool ok = std::isfinite(hip_deg[i]) && std::isfinite(knee_deg[i]);
    out.valid[i] = ok;
    out.angles[i].hip[index(side)].flexion = ok ? rad(hip_deg[i]) : 0.0;
    out.angles[i].knee[index(side)].flexion = ok ? rad(knee_deg[i]) : 0.0;
  }
  return out;
}

Series reference_series(const CsvTable& t, const std::string& time_col, double time_scale, const std::string& col) {
  Series s;
  s.source = t.path;
  s.t = t.numbers(time_col);
  for (double& x : s.t) x *= time_scale;
  require_increasing(t, time_col, s.t);
  s.v = t.numbers(col);
  check_series(s);
  return s;
}

Series csv_reference(const std::string& path, std::vector<std::string>& notes) {
  const CsvTable r = read_csv(path);
  notes.insert(notes.end(), r.warnings.begin(), r.warnings.end());
  return reference_series(r, "time_s", 1.0, "com_height_m");
}

// What each reference point is, by the names a C3D file or Nexus export
// gives its points (a "Subject:" prefix matched off), and where a Nexus
// export keeps them: Plug-in Gait's outputs and modelled markers in Model
// Outputs, the labelled markers in Trajectories.
struct ReferencePointSpec {
  std::vector<std::string> names;
  const char* description;
  const char* nexus_section;
  const char* nexus_noun;  // what the section calls one: "output" (Model Outputs) or "trajectory"
};

ReferencePointSpec spec_of(ReferencePoint p) {
  switch (p) {
    case ReferencePoint::HipJointCentres:
      return {{"LHJC", "RHJC"}, "Plug-in Gait's hip joint centres", "Model Outputs", "output"};
    case ReferencePoint::PelvisMarkers:
      return {{"LASI", "RASI", "LPSI", "RPSI"}, "the pelvis markers", "Trajectories", "trajectory"};
    case ReferencePoint::CentreOfMass:
      break;
  }
  return {{"CentreOfMass"}, "Plug-in Gait's whole-body centre of mass", "Model Outputs", "output"};
}

std::string joined(const std::vector<std::string>& v, const char* separator) {
  std::string out;
  for (const std::string& x : v) out += (out.empty() ? "" : separator) + x;
  return out;
}

// The unit of a reference point's Z, as a factor to metres.
double metres_per(const std::string& unit) { return unit == "mm" ? 1e-3 : unit == "m" ? 1.0 : 0.0; }

// The mean of `points` heights at each time of t, z(frame, k) being point
// k's Z [m] (NaN when not seen); frames where one is missing are left out.
template <class ZOf>
Series mean_heights(const std::string& path, const std::vector<double>& t, size_t points, ZOf z) {
  Series s;
  s.source = path;
  for (size_t i = 0; i < t.size(); ++i) {
    double sum = 0;
    for (size_t k = 0; k < points; ++k) sum += z(i, k);
    if (!std::isfinite(sum)) continue;
    s.t.push_back(t[i]);
    s.v.push_back(sum / static_cast<double>(points));
  }
  return s;
}

std::string reference_note(const std::string& path, const std::vector<std::string>& columns, size_t seen,
                           size_t frames, const char* seen_word) {
  return path + ": reference = " + (columns.size() == 1 ? columns[0] : "mean of " + joined(columns, ", ")) +
         " in metres, " + std::to_string(seen) + " of " + std::to_string(frames) + " frames " + seen_word;
}

// A reference point in a C3D file (POINT:UNITS mm or m).
Series c3d_reference(const std::string& path, ReferencePoint point, std::vector<std::string>& notes) {
  const ReferencePointSpec spec = spec_of(point);
  const C3dFile c = read_c3d(path);
  notes.insert(notes.end(), c.warnings.begin(), c.warnings.end());
  std::vector<size_t> index;
  std::vector<std::string> missing, columns;
  for (const std::string& name : spec.names) {
    const int i = c.find(name);
    if (i < 0) missing.push_back(name);
    else {
      index.push_back(static_cast<size_t>(i));
      columns.push_back(c.labels[static_cast<size_t>(i)] + " Z");
    }
  }
  if (!missing.empty())
    throw Error(path + ": no " + joined(missing, " or ") + " point (" + spec.description + ") among its " +
                std::to_string(c.labels.size()) + " points, for the reference height");
  const double to_m = metres_per(c.units);
  if (to_m == 0) throw Error(path + ": POINT:UNITS is '" + c.units + "', not mm or m: the reference height's unit is unknown");
  std::vector<double> t(c.frames);
  for (size_t i = 0; i < c.frames; ++i) t[i] = static_cast<double>(c.first_frame - 1 + static_cast<long>(i)) / c.rate_hz;
  const Series s = mean_heights(path, t, index.size(), [&](size_t f, size_t k) { return c.at(f, index[k], 2) * to_m; });
  notes.push_back(reference_note(path, columns, s.t.size(), c.frames, "seen"));
  check_series(s);
  return s;
}

// The same in a Vicon Nexus text export, in the section that keeps the
// point, each Z in the unit of its units line (mm or m).
Series nexus_reference(const std::string& path, ReferencePoint point, std::vector<std::string>& notes) {
  const ReferencePointSpec spec = spec_of(point);
  const NexusSelection wanted{spec.nexus_section, spec.names};
  const NexusExport x = read_nexus_export(path, &wanted);
  notes.insert(notes.end(), x.warnings.begin(), x.warnings.end());
  const NexusSection& m = x.section(spec.nexus_section, std::string("the reference height is ") + spec.description);
  const std::string noun = spec.nexus_noun;
  std::vector<size_t> index;
  std::vector<std::string> missing, columns;
  for (const std::string& name : spec.names) {
    const int i = m.find(name);
    if (i < 0) missing.push_back(name);
    else index.push_back(static_cast<size_t>(i));
  }
  const size_t n = m.outputs.size();
  const std::string counted = std::to_string(n) + (noun == "output" ? (n == 1 ? " model output" : " model outputs")
                                                                    : (n == 1 ? " trajectory" : " trajectories"));
  if (!missing.empty())
    throw Error(where(path, m.line + 2, "no " + joined(missing, " or ") + " " + noun + " (" + spec.description +
                                            ") among its " + counted + ", for the reference height"));
  std::vector<std::vector<double>> z;
  std::vector<double> to_m;
  for (size_t i : index) {
    const std::string column = m.column(i, "Z"), unit = m.unit(i, "Z");
    to_m.push_back(metres_per(unit));
    if (to_m.back() == 0)
      throw Error(where(path, m.table.header_line + (unit.empty() ? 0 : 1),
                        column + (unit.empty() ? " has no unit (the export has no units line)" : " is in '" + unit + "'") +
                            ", not mm or m: the reference height's unit is unknown"));
    columns.push_back(column);
    z.push_back(m.table.numbers(column, true));
  }
  const std::vector<double> t = m.times_s();
  const Series s = mean_heights(path, t, index.size(), [&](size_t f, size_t k) { return z[k][f] * to_m[k]; });
  notes.push_back(reference_note(path, columns, s.t.size(), t.size(), "computed"));
  check_series(s);
  return s;
}

}  // namespace

void RecordedSubject::validate() const {
  auto range = [](const char* name, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      throw Error(std::string("recorded subject: ") + name + " = " + std::to_string(v) + " is outside " +
                  std::to_string(lo) + " .. " + std::to_string(hi));
  };
  range("height_m", height_m, 0.5, 2.5);
  range("leg_length_m", leg_length_m, 0.3, 1.5);
  range("leg_length_m / height_m", leg_length_m / height_m, 0.3, 0.7);
  range("speed_mps", speed_mps, 0.1, 3.0);
}

Dataset dataset_from_kinematics_csv(const std::string& angles_csv, const std::string& reference_csv,
                                    const RecordedSubject& subject, std::vector<std::string>* notes) {
  subject.validate();
  const std::string sd = side_code(subject.side);
  const FlexionSeries a = read_flexion(angles_csv, subject.side);
  const std::vector<double>& t = a.t_s;
  const SideAngles sa = side_angles(a.hip_deg, a.knee_deg, subject.side);
  if (notes != nullptr) notes->insert(notes->end(), a.notes.begin(), a.notes.end());
  std::vector<std::string> reference_notes;
  const bool c3d = has_c3d_extension(reference_csv), nexus = !c3d && is_nexus_export(reference_csv);
  if (!c3d && !nexus && subject.reference_point != ReferencePoint::CentreOfMass)
    throw Error(reference_csv + ": a reference CSV gives its com_height_m column; the reference point (hip joint "
                "centres, pelvis markers) is chosen in a C3D file or Nexus export");
  const Series com = c3d     ? c3d_reference(reference_csv, subject.reference_point, reference_notes)
                     : nexus ? nexus_reference(reference_csv, subject.reference_point, reference_notes)
                             : csv_reference(reference_csv, reference_notes);
  if (notes != nullptr) notes->insert(notes->end(), reference_notes.begin(), reference_notes.end());

  PairContext ctx;
  ctx.subject = subject.subject;
  ctx.profile = subject.profile;
  ctx.side = subject.side;
  ctx.height_m = subject.height_m;
  ctx.leg_ratio = subject.leg_length_m / subject.height_m;
  ctx.min_start_s = subject.min_start_s;
  ctx.speed_mps = [v = subject.speed_mps](double, double) { return v; };
  Dataset d;
  d.pairs = pair_cycles(segment_angle_series(t, sa.angles, sa.valid, angles_csv), com, ctx);
  require_pairs(d, angles_csv);
  d.header_json = json{{"generator", "bws kinematics CSV + reference CSV"},
                       {"software", {{"version", kVersion}}},
                       {"angles_csv", angles_csv},
                       {"angles_columns", {{"time", a.time_column}, {"hip", a.hip_column}, {"knee", a.knee_column}}},
                       {"angles_notes", a.notes},
                       {"reference_csv", reference_csv},
                       {"subject",
                        {{"id", subject.subject},
                         {"height_m", subject.height_m},
                         {"leg_length_m", subject.leg_length_m},
                         {"speed_mps", subject.speed_mps},
                         {"side", sd},
                         {"profile", estimation::profile_name(subject.profile)}}}}
                      .dump();
  return d;
}


namespace {
// A session's CSV time column: utime_us, or utime in sessions written before
// 2026-12-25 (the header then carried no unit).
std::string utime_column(const CsvTable& t) { return t.has_column("utime_us") ? "utime_us" : "utime"; }
}  // namespace

Dataset dataset_from_session(const std::string& dir, const SessionOptions& opt, std::vector<std::string>* notes) {
  const std::string manifest_path = dir + "/manifest.json";
  require_regular_file(manifest_path, manifest_path);
  std::ifstream in(manifest_path);
  if (!in) throw Error(manifest_path + ": cannot open session manifest (missing or unreadable)");
  json m;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  strict_json::require_shallow(text, manifest_path);
  try {
    m = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(manifest_path + ": not valid JSON: " + e.what());
  }
  auto param = [&](const char* key) -> const json& {
    if (!m.contains("parameters") || !m["parameters"].contains(key))
      throw Error(manifest_path + ": missing parameters." + key);
    return m["parameters"][key];
  };
  const double height = param("height_m").get<double>();
  const double leg_ratio = param("leg_ratio").get<double>();
  const double speed = param("speed_mps").get<double>();
  const double stand_s = param("stand_s").get<double>();
  const std::string profile = param("profile").get<std::string>();
  const std::string severity = param("severity").get<std::string>();
  const std::string paretic = param("paretic_side").get<std::string>();
  if (paretic != "r" && paretic != "l")
    throw Error(manifest_path + ": parameters.paretic_side = '" + paretic + "' is not r or l");
  const Side side = opt.side ? *opt.side : (paretic == "r" ? Side::Left : Side::Right);
  SubjectProfile prof = SubjectProfile::Healthy;
  if (profile == "hemiplegic")
    prof = severity == "III" ? SubjectProfile::HemiplegicIII : SubjectProfile::HemiplegicIV;
  else if (profile != "healthy")
    throw Error(manifest_path + ": parameters.profile = '" + profile + "' is not healthy or hemiplegic");

  const CsvTable j = read_csv(dir + "/csv/BWS_JOINTS.csv");
  const int s = index(side);
  const std::string time_column = utime_column(j);
  std::vector<double> t = j.numbers(time_column);
  require_increasing(j, time_column, t);
  for (double& x : t) x *= 1e-6;
  SideAngles sa = side_angles(j.numbers("hip_deg_" + std::to_string(s) + "_0"),
                              j.numbers("knee_deg_" + std::to_string(s) + "_0"), side);
  const std::vector<double> valid = j.numbers("valid_" + std::to_string(s));
  for (size_t i = 0; i < valid.size(); ++i) sa.valid[i] = sa.valid[i] && valid[i] != 0;
  const CsvTable truth = read_csv(dir + "/csv/BWS_TRUTH.csv");
  const Series com = reference_series(truth, utime_column(truth), 1e-6, "com_height_m");
  // A session cut off by a crash can end inside a CSV row; it is left out.
  for (const CsvTable* table : {&j, &truth})
    if (notes != nullptr) notes->insert(notes->end(), table->warnings.begin(), table->warnings.end());

  PairContext ctx;
  ctx.subject = opt.subject;
  ctx.profile = prof;
  ctx.side = side;
  ctx.height_m = height;
  ctx.leg_ratio = leg_ratio;
  ctx.min_start_s = stand_s + opt.skip_walking_s;
  ctx.speed_mps = [speed](double, double) { return speed; };
  Dataset d;
  d.pairs = pair_cycles(segment_angle_series(t, sa.angles, sa.valid, j.path), com, ctx);
  require_pairs(d, dir);
  d.header_json = json{{"generator", "bws simulate session"},
                       {"software", {{"version", kVersion}}},
                       {"session", dir},
                       {"session_id", m.value("session_id", "")},
                       {"side", side_code(side)},
                       {"subject", opt.subject},
                       {"parameters", m["parameters"]}}
                      .dump();
  return d;
}

Dataset dataset_from_gaittoolbox(const kinematics::GaittoolboxTrial& trial, Side side, int32_t subject,
                                 GaittoolboxInfo* info) {
  const kinematics::ImuRecording rec = kinematics::read_gaittoolbox_vicon(trial);
  const std::string& vicon = rec.source;
  const CsvTable v = read_csv(vicon, "//");
  if (v.rows.size() != rec.frames.size())
    throw Error(vicon + ": " + std::to_string(v.rows.size()) + " rows but the Vicon orientations have " +
                std::to_string(rec.frames.size()));
  // Angles from the Vicon segment orientations, which the reader already gives
  // in bws segment frames: identity sensor-to-segment (docs/kinematics.md).
  std::array<Eigen::Quaterniond, kNumSegments> identity;
  for (auto& q : identity) q.setIdentity();
  const kinematics::JointAngleEstimator est(identity);
  std::vector<kinematics::AngleSample> samples(rec.frames.size());
  for (size_t i = 0; i < samples.size(); ++i) est.compute(rec.frames[i], samples[i]);
  const std::vector<kinematics::GaitCycle> cycles = kinematics::segment_offline(samples, rec.rate_hz).cycles;

  Series pelv;
  pelv.source = vicon + " PELV_3";
  for (const ImuFrame& f : rec.frames) pelv.t.push_back(f.t_s);
  pelv.v = v.numbers("PELV_3");
  check_series(pelv);
  const std::vector<double> px = v.numbers("PELV_1"), py = v.numbers("PELV_2");
  const std::string hjc_col = side == Side::Right ? "RFEP_3" : "LFEP_3";
  const std::vector<double> hjc = v.numbers(hjc_col), lhjc = v.numbers("LFEP_3"), rhjc = v.numbers("RFEP_3");

  // Leg length: the hip joint centre is highest at mid-stance of its own leg,
  // with the knee nearly straight, so the per-cycle maximum of the side's HJC
  // height (floor at Vicon z = 0) estimates the standing HJC height; the median
  // over cycles resists a cycle with a marker glitch. Slightly low, since the
  // knee keeps a few degrees of flexion at mid-stance.
  std::vector<double> peaks;
  int n_side = 0;
  for (const auto& c : cycles) {
    if (c.side != side) continue;
    ++n_side;
    double mx = -1e9;
    for (size_t i = 0; i < hjc.size(); ++i)
      if (pelv.t[i] >= c.t_start_s && pelv.t[i] < c.t_end_s) mx = std::max(mx, hjc[i]);
    peaks.push_back(mx);
  }
  if (n_side < 2) throw Error(vicon + ": fewer than 2 gait cycles detected on side " + side_code(side));
  const double leg = median(peaks);
  const double height = leg / kWinterLegRatio;

  PairContext ctx;
  ctx.subject = subject;
  ctx.profile = SubjectProfile::Recorded;
  ctx.side = side;
  ctx.height_m = height;
  ctx.leg_ratio = kWinterLegRatio;
  // Overground walk with a turn: speed over a cycle = pelvis horizontal path
  // length / duration (Vicon is mm-precise, so the path is not noise-inflated).
  ctx.speed_mps = [&](double t0, double t1) {
    double len = 0;
    for (size_t i = 1; i < px.size(); ++i)
      if (pelv.t[i - 1] >= t0 && pelv.t[i] <= t1) len += std::hypot(px[i] - px[i - 1], py[i] - py[i - 1]);
    return len / (t1 - t0);
  };
  Dataset d;
  d.pairs = pair_cycles(cycles, pelv, ctx);
  require_pairs(d, vicon);
  double mean_speed = 0;
  for (const auto& p : d.pairs) mean_speed += p.speed_mps;
  mean_speed /= static_cast<double>(d.pairs.size());
  double offset = 0;
  for (size_t i = 0; i < pelv.v.size(); ++i) offset += pelv.v[i] - 0.5 * (lhjc[i] + rhjc[i]);
  offset /= static_cast<double>(pelv.v.size());
  GaittoolboxInfo inf{leg, height, mean_speed, offset, n_side};
  if (info) *info = inf;
  d.header_json = json{{"generator", "gaittoolbox Vicon (angles from segment orientations, reference PELV_3)"},
                       {"software", {{"version", kVersion}}},
                       {"source", vicon},
                       {"trial", trial.name},
                       {"side", side_code(side)},
                       {"subject", subject},
                       {"estimates",
                        {{"leg_length_m", inf.leg_length_m},
                         {"height_m", inf.height_m},
                         {"leg_ratio", kWinterLegRatio},
                         {"mean_speed_mps", inf.mean_speed_mps},
                         {"pelv_above_hjc_m", inf.pelv_above_hjc_m}}}}
                      .dump();
  return d;
}

}  // namespace bws::datasets
