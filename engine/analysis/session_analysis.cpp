// analyze_session: the manifest gives the subject and the conditions (capture
// segments); the log gives the data. Definitions of every metric:
// docs/analysis.md.
#include "analysis/session_analysis.hpp"
#include "core/input_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "analysis/gait_metrics.hpp"
#include "analysis/session_data.hpp"
#include "bws/lift_command_t.hpp"
#include "core/error.hpp"
#include "core/strict_json.hpp"

namespace bws::analysis {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Segment {
  std::string name, phase;
  double start_s = 0.0, end_s = 0.0;
};

// ---- manifest --------------------------------------------------------------

class Manifest {
 public:
  Manifest(json j, std::string file) : j_(std::move(j)), file_(std::move(file)) {}

  // The value at a dotted path ("subject.height_m"), nullptr when absent.
  const json* find(const std::string& path) const {
    const json* at = &j_;
    std::stringstream ss(path);
    std::string part;
    while (std::getline(ss, part, '.')) {
      if (!at->is_object() || !at->contains(part)) return nullptr;
      at = &(*at)[part];
    }
    return at;
  }
  std::string string(const std::string& path, const std::string& fallback) const {
    const json* v = find(path);
    if (!v) return fallback;
    if (!v->is_string()) fail(path, "a string", *v);
    return v->get<std::string>();
  }
  double number(const std::string& path) const {
    const json* v = find(path);
    if (!v) return kNaN;
    if (!v->is_number()) fail(path, "a number", *v);
    return v->get<double>();
  }
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const json& got) const {
    throw Error(file_ + ": key " + key + ": expected " + expected + ", got " + strict_json::value_text(got));
  }
  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw Error(file_ + ": key " + key + ": " + message);
  }
  const std::string& file() const { return file_; }

 private:
  json j_;
  std::string file_;
};

Manifest load_manifest(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  if (!fs::is_directory(dir)) throw Error(dir.string() + ": no such session folder");
  require_regular_file(file.string(), file.string());
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open the session manifest (not a session folder?)");
  std::stringstream ss;
  ss << in.rdbuf();
  Manifest m(strict_json::parse(ss.str(), file.string()), file.string());
  const json* format = m.find("format");
  if (!format) m.fail("format", "missing (expected \"bws-session/1\")");
  if (*format != "bws-session/1") m.fail("format", "\"bws-session/1\"", *format);
  return m;
}

std::vector<Segment> segments_of(const Manifest& m) {
  std::vector<Segment> out;
  const json* s = m.find("segments");
  if (!s) return out;
  if (!s->is_array()) m.fail("segments", "an array", *s);
  for (size_t i = 0; i < s->size(); ++i) {
    const json& e = (*s)[i];
    const std::string key = "segments[" + std::to_string(i) + "]";
    if (!e.is_object()) m.fail(key, "an object", e);
    auto text = [&](const char* k, bool required) -> std::string {
      if (!e.contains(k)) {
        if (required) m.fail(key + "." + k, "missing");
        return "";
      }
      if (!e[k].is_string()) m.fail(key + "." + k, "a string", e[k]);
      return e[k].get<std::string>();
    };
    auto num = [&](const char* k) {
      if (!e.contains(k)) m.fail(key + "." + k, "missing");
      if (!e[k].is_number()) m.fail(key + "." + k, "a number", e[k]);
      return e[k].get<double>();
    };
    Segment seg{text("name", true), text("phase", false), num("start_s"), num("end_s")};
    if (!(seg.end_s > seg.start_s))
      m.fail(key, "end_s " + strict_json::number_text(seg.end_s) + " is not after start_s " +
                      strict_json::number_text(seg.start_s));
    out.push_back(seg);
  }
  return out;
}

void read_subject(const Manifest& m, SessionAnalysis& a) {
  a.subject = m.string("subject.pseudonym", "");
  a.body_height_m = m.find("subject.height_m") ? m.number("subject.height_m") : m.number("parameters.height_m");
  a.mass_kg = m.find("subject.mass_kg") ? m.number("subject.mass_kg") : m.number("parameters.mass_kg");
  if (m.find("subject.paretic_side")) {
    a.paretic_side = m.string("subject.paretic_side", "");
    if (a.paretic_side != "right" && a.paretic_side != "left" && a.paretic_side != "none")
      m.fail("subject.paretic_side", "expected \"right\", \"left\" or \"none\", got \"" + a.paretic_side + "\"");
    a.lovett = m.string("subject.lovett", "");
    return;
  }
  // `bws simulate` sessions describe the virtual walker in "parameters".
  const std::string profile = m.string("parameters.profile", "");
  if (profile != "hemiplegic") {
    a.paretic_side = "none";
    return;
  }
  const std::string side = m.string("parameters.paretic_side", "r");
  if (side != "r" && side != "l") m.fail("parameters.paretic_side", "expected \"r\" or \"l\", got \"" + side + "\"");
  a.paretic_side = side == "r" ? "right" : "left";
  a.lovett = m.string("parameters.severity", "");
}

// ---- per condition ---------------------------------------------------------

// Session-wide series derived once and shared by all conditions.
struct Derived {
  bool insoles = false, truth = false;
  std::array<std::vector<Stride>, 2> kin_strides, insole_strides;
  std::array<EventTimes, 2> insole_events;
  std::array<std::vector<TimeValue>, 2> knee_velocity;
};

Derived derive(const SessionData& d) {
  Derived x;
  x.insoles = !d.foot.empty();
  x.truth = !d.truth_com_m.empty();
  for (int s = 0; s < 2; ++s) {
    const auto i = static_cast<size_t>(s);
    x.kin_strides[i] = strides(d.events[i]);
    if (x.insoles) {
      x.insole_events[i] = insole_events(d.foot, s);
      x.insole_strides[i] = strides(x.insole_events[i]);
    }
    x.knee_velocity[i] = knee_velocity(d.joints, s);
  }
  return x;
}

bool inside(const Segment& seg, double from, double to) { return from >= seg.start_s && to <= seg.end_s; }

std::vector<Stride> strides_in(const std::vector<Stride>& all, const Segment& seg) {
  std::vector<Stride> out;
  for (const auto& s : all)
    if (inside(seg, s.heel_strike_s, s.end_s)) out.push_back(s);
  return out;
}

// 100 |P - N| / (0.5 (P + N)), pairing each paretic stride with the
// non-paretic stride that starts inside it.
MeanSd asymmetry(const std::vector<Stride>& paretic, const std::vector<Stride>& non_paretic) {
  std::vector<double> v;
  for (const auto& p : paretic) {
    const auto n = std::find_if(non_paretic.begin(), non_paretic.end(), [&](const Stride& q) {
      return q.heel_strike_s >= p.heel_strike_s && q.heel_strike_s < p.end_s;
    });
    if (n == non_paretic.end()) continue;
    const double a = p.stance_pct(), b = n->stance_pct();
    v.push_back(100.0 * std::abs(a - b) / (0.5 * (a + b)));
  }
  return mean_sd(v);
}

void side_metrics(const SessionData& d, const Derived& x, const Segment& seg, int s, const AnalysisOptions& opt,
                  SideMetrics& out) {
  const auto i = static_cast<size_t>(s), c = static_cast<size_t>(1 - s);
  std::vector<double> hip, knee;
  std::vector<std::array<double, kCurvePoints>> hip_curves, knee_curves;
  for (const auto& cy : d.cycles[i]) {
    if (!inside(seg, cy.start_s, cy.end_s)) continue;
    ++out.cycles;
    hip.push_back(flexion_range(d.joints, s, true, cy.start_s, cy.end_s));
    knee.push_back(flexion_range(d.joints, s, false, cy.start_s, cy.end_s));
    if (opt.include_curves) {
      hip_curves.push_back(cy.hip_flexion_deg);
      knee_curves.push_back(cy.knee_flexion_deg);
    }
  }
  out.hip_rom_deg = mean_sd(hip);
  out.knee_rom_deg = mean_sd(knee);
  out.hip_flexion_deg = curve_of(hip_curves);
  out.knee_flexion_deg = curve_of(knee_curves);

  std::vector<double> stance, swing;
  for (const auto& st : strides_in(x.kin_strides[i], seg)) {
    stance.push_back(st.stance_pct());
    swing.push_back(100.0 - st.stance_pct());
  }
  out.stance_pct_kinematics = mean_sd(stance);
  out.swing_pct_kinematics = mean_sd(swing);

  // Sub-phase windows (also those of the knee velocity) come from the insoles
  // when the session has them, else from the kinematic events of both legs.
  const auto& window_strides = x.insoles ? x.insole_strides[i] : x.kin_strides[i];
  const auto& contra = x.insoles ? x.insole_events[c] : d.events[c];
  std::vector<double> ins_stance, ins_swing, loading, single, pre, v_mid, v_pre;
  for (const auto& st : strides_in(window_strides, seg)) {
    if (x.insoles) {
      ins_stance.push_back(st.stance_pct());
      ins_swing.push_back(100.0 - st.stance_pct());
    }
    SubPhases sp;
    if (!sub_phases(st, contra, sp)) continue;
    if (x.insoles) {
      loading.push_back(sp.loading_response_pct);
      single.push_back(sp.single_support_pct);
      pre.push_back(sp.pre_swing_pct);
    }
    v_mid.push_back(mean_in(x.knee_velocity[i], sp.contra_toe_off_s, sp.contra_heel_strike_s));
    v_pre.push_back(mean_in(x.knee_velocity[i], sp.contra_heel_strike_s, st.toe_off_s));
  }
  out.stance_pct_insole = mean_sd(ins_stance);
  out.swing_pct_insole = mean_sd(ins_swing);
  out.loading_response_pct = mean_sd(loading);
  out.single_support_pct = mean_sd(single);
  out.pre_swing_pct = mean_sd(pre);
  out.knee_velocity_midstance_degps = mean_sd(v_mid);
  out.knee_velocity_preswing_degps = mean_sd(v_pre);
}

void lift_and_belt(const SessionData& d, const Segment& seg, Condition& c) {
  std::map<int, int> modes;
  double beta = 0.0, ratio = 0.0;
  int n = 0;
  for (const auto& l : d.lift) {
    if (l.t_s < seg.start_s || l.t_s >= seg.end_s) continue;
    beta += l.beta;
    ratio += l.support_ratio;
    ++n;
    if (l.mode == lift_command_t::MODE_CONSTANT_FORCE || l.mode == lift_command_t::MODE_VCHA ||
        l.mode == lift_command_t::MODE_BLEND)
      ++modes[l.mode];
  }
  if (n > 0) {
    c.beta = beta / n;
    c.support_ratio = ratio / n;
  }
  // The strategy is the support mode held for most of the segment; hold,
  // idle and planned moves are not strategies.
  c.strategy = "none";
  int best = 0;
  for (const auto& [mode, count] : modes) {
    if (count <= best) continue;
    best = count;
    c.strategy = mode == lift_command_t::MODE_CONSTANT_FORCE ? "constant" : mode == lift_command_t::MODE_VCHA ? "vcha" : "blend";
  }
  double speed = 0.0;
  int m = 0;
  for (const auto& b : d.belt_mps)
    if (b.t_s >= seg.start_s && b.t_s < seg.end_s) {
      speed += b.value;
      ++m;
    }
  if (m > 0) c.speed_mps = speed / m;
}

void com_metrics(const SessionData& d, const Segment& seg, int non_paretic, double height_m, const AnalysisOptions& opt,
                 Condition& c) {
  std::vector<std::array<double, kCurvePoints>> curves;
  std::vector<double> peak_diff, range;
  for (const auto& cy : d.cycles[static_cast<size_t>(non_paretic)]) {
    if (!inside(seg, cy.start_s, cy.end_s)) continue;
    std::array<double, kCurvePoints> h{};
    bool complete = true;
    for (int k = 0; k < kCurvePoints; ++k) {
      const double t = cy.start_s + (cy.end_s - cy.start_s) * k / kCurvePoints;
      h[static_cast<size_t>(k)] = interpolate(d.truth_com_m, t) / height_m;
      complete = complete && std::isfinite(h[static_cast<size_t>(k)]);
    }
    if (!complete) continue;
    // The two peaks: the highest point of each half of the cycle (each half
    // holds one single-support phase).
    const auto half = h.begin() + kCurvePoints / 2;
    peak_diff.push_back(*std::max_element(h.begin(), half) - *std::max_element(half, h.end()));
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& tv : d.truth_com_m)
      if (tv.t_s >= cy.start_s && tv.t_s <= cy.end_s) {
        lo = std::min(lo, tv.value);
        hi = std::max(hi, tv.value);
      }
    range.push_back((hi - lo) * 1e3);
    curves.push_back(h);
  }
  if (opt.include_curves) c.com_height_norm = curve_of(curves);
  c.com_peak_difference_norm = mean_sd(peak_diff);
  c.com_range_mm = mean_sd(range);
}

// The prediction against the truth over the predicted cycle, scored as the
// engine scores it (session/simulation/com_estimator.cpp): point i at the sum
// of the first i time steps after the cycle start, linear in between, the last
// point held; from the cycle start until the predicted duration or the
// cycle's actual end, whichever comes first.
void estimation_metrics(const SessionData& d, const Segment& seg, Condition& c) {
  std::vector<double> rmse;
  double max_err = 0.0;
  for (const auto& p : d.predictions) {
    if (p.side != 0 && p.side != 1) continue;
    const auto& cycles = d.cycles[static_cast<size_t>(p.side)];
    const auto cy = std::find_if(cycles.begin(), cycles.end(), [&](const CycleRecord& r) { return r.index == p.cycle_index; });
    if (cy == cycles.end() || !inside(seg, cy->start_s, cy->end_s) || !(p.duration_s > 0.0)) continue;
    std::array<double, kCurvePoints> tp{};
    tp[0] = cy->start_s;
    for (int k = 1; k < kCurvePoints; ++k) tp[static_cast<size_t>(k)] = tp[static_cast<size_t>(k - 1)] + p.dt_s[static_cast<size_t>(k - 1)];
    const double until = std::min(cy->start_s + p.duration_s, cy->end_s);
    double ss = 0.0;
    int n = 0;
    for (const auto& tv : d.truth_com_m) {
      if (tv.t_s < cy->start_s || tv.t_s > until) continue;
      double v = p.height_norm[kCurvePoints - 1];
      const auto up = std::upper_bound(tp.begin(), tp.end(), tv.t_s);
      if (up != tp.end()) {
        const auto j = static_cast<size_t>(up - tp.begin() - 1);
        const double w = (tv.t_s - tp[j]) / (tp[j + 1] - tp[j]);
        v = (1.0 - w) * p.height_norm[j] + w * p.height_norm[j + 1];
      }
      const double err_mm = (v * p.body_height_m - tv.value) * 1e3;
      ss += err_mm * err_mm;
      max_err = std::max(max_err, std::abs(err_mm));
      ++n;
    }
    if (n == 0) continue;
    rmse.push_back(std::sqrt(ss / n));
  }
  c.predictions = static_cast<int>(rmse.size());
  c.estimation_rmse_mm = mean_sd(rmse);
  if (!rmse.empty()) c.estimation_max_error_mm = max_err;
}

std::string span(const Segment& seg) {
  return strict_json::number_text(seg.start_s) + " .. " + strict_json::number_text(seg.end_s) + " s";
}

Condition analyze_condition(const SessionData& d, const Derived& x, const Segment& seg, const SessionAnalysis& a,
                            const AnalysisOptions& opt, std::vector<std::string>& issues) {
  Condition c;
  c.name = seg.name;
  c.phase = seg.phase;
  c.start_s = seg.start_s;
  c.end_s = seg.end_s;
  lift_and_belt(d, seg, c);
  for (int s = 0; s < 2; ++s) {
    side_metrics(d, x, seg, s, opt, c.side[static_cast<size_t>(s)]);
    if (c.side[static_cast<size_t>(s)].cycles == 0)
      issues.push_back("condition " + seg.name + ": no " + (s == 0 ? "right" : "left") + " gait cycles inside " + span(seg));
  }
  // A subject without a paretic side: right stands in for paretic.
  const int p = a.paretic_side == "left" ? 1 : 0, np = 1 - p;
  c.stance_asymmetry_pct_kinematics = asymmetry(strides_in(x.kin_strides[static_cast<size_t>(p)], seg),
                                                strides_in(x.kin_strides[static_cast<size_t>(np)], seg));
  if (x.insoles)
    c.stance_asymmetry_pct_insole = asymmetry(strides_in(x.insole_strides[static_cast<size_t>(p)], seg),
                                              strides_in(x.insole_strides[static_cast<size_t>(np)], seg));
  if (x.truth && std::isfinite(a.body_height_m) && a.body_height_m > 0.0) com_metrics(d, seg, np, a.body_height_m, opt, c);
  if (x.truth) estimation_metrics(d, seg, c);
  for (const auto& t : d.safety)
    if (t.t_s >= seg.start_s && t.t_s < seg.end_s) c.safety.push_back(t);
  return c;
}

}  // namespace

SessionAnalysis analyze_session(const std::string& session_dir, const AnalysisOptions& options) {
  const fs::path dir(session_dir);
  const Manifest m = load_manifest(dir);
  SessionAnalysis a;
  a.session_dir = session_dir;
  if (!m.find("session_id")) m.fail("session_id", "missing");
  a.session_id = m.string("session_id", "");
  read_subject(m, a);
  a.protocol = m.string("protocol.path", "");
  a.outcome = m.string("outcome", "");
  std::vector<Segment> segments = segments_of(m);

  const fs::path log = dir / m.string("files.log", "events.lcmlog");
  if (!fs::exists(log)) throw Error(log.string() + ": no such file (the session's event log)");
  SessionData d = read_session_log(log.string());
  a.issues = std::move(d.issues);
  a.safety = d.safety;
  const Derived x = derive(d);
  if (!x.insoles) a.issues.push_back(log.string() + ": no decodable BWS_FOOT events: insole stance and sub-phases not computed");
  if (!x.truth)
    a.issues.push_back(log.string() + ": no decodable BWS_TRUTH events: CoM height and estimation error not computed");
  if (x.truth && !(a.body_height_m > 0.0))
    a.issues.push_back(m.file() + ": no subject height: CoM height / body height not computed");

  if (segments.empty()) {
    // One condition over the walking part: first to last gait cycle.
    double from = INFINITY, to = -INFINITY;
    for (const auto& side : d.cycles)
      for (const auto& c : side) {
        from = std::min(from, c.start_s);
        to = std::max(to, c.end_s);
      }
    if (from < to) segments.push_back({"session", "walking", from, to});
    else a.issues.push_back(log.string() + ": no gait cycles: no condition to analyse");
  }
  for (const auto& seg : segments) a.conditions.push_back(analyze_condition(d, x, seg, a, options, a.issues));
  return a;
}

}  // namespace bws::analysis
