// The session report: header, overview across conditions, one section per
// condition (the paper's Fig. 6-8 figures and the metrics table), the lift
// trajectory against the prediction, safety events.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "report/html.hpp"
#include "core/error.hpp"
#include "core/input_file.hpp"
#include "core/strict_json.hpp"
#include "report/report.hpp"
#include "report/svg.hpp"

namespace bws::report {
namespace {

namespace fs = std::filesystem;
using analysis::Condition;
using analysis::Curve;
using analysis::MeanSd;
using analysis::SessionAnalysis;
using svg::escape;
using svg::num;

const char* kParetic = "#d62728";
const char* kNonParetic = "#1f77b4";
// Condition colours in the overview figures (colour-blind-safe order first).
const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                          "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

// Which side index is paretic, and how each side is named in the page.
struct Sides {
  size_t first = 0, second = 1;  // [paretic, non-paretic], or [right, left] without a paretic side
  std::string label[2];
  std::string key[2];  // data-side values
};

Sides sides_of(const SessionAnalysis& a) {
  Sides s;
  if (a.paretic_side == "right" || a.paretic_side == "left") {
    s.first = a.paretic_side == "right" ? 0 : 1;
    s.second = 1 - s.first;
    const std::string other = a.paretic_side == "right" ? "left" : "right";
    s.label[0] = "paretic (" + a.paretic_side + ")";
    s.label[1] = "non-paretic (" + other + ")";
    s.key[0] = "paretic";
    s.key[1] = "non-paretic";
  } else {
    s.label[0] = s.key[0] = "right";
    s.label[1] = s.key[1] = "left";
  }
  return s;
}

std::vector<double> cycle_x() {
  std::vector<double> x(analysis::kCurvePoints);
  for (int i = 0; i < analysis::kCurvePoints; ++i) x[static_cast<size_t>(i)] = i;
  return x;
}

svg::Series curve_series(const std::string& label, const Curve& c, const std::string& color, bool band = true) {
  svg::Series s;
  s.label = label + " (n=" + std::to_string(c.n) + ")";
  s.x = cycle_x();
  s.color = color;
  if (c.n == 0) {
    s.y.assign(s.x.size(), analysis::kNaN);  // no cycles: nothing to draw, not a zero line
    return s;
  }
  s.y.assign(c.mean.begin(), c.mean.end());
  if (band) s.sd.assign(c.sd.begin(), c.sd.end());
  return s;
}

svg::PlotSpec cycle_spec(const std::string& id, const std::string& kind, const std::string& title,
                         const std::string& y_label) {
  svg::PlotSpec p;
  p.id = id;
  p.kind = kind;
  p.title = title;
  p.x_label = "% of gait cycle (hip peak to hip peak)";
  p.y_label = y_label;
  p.x_lo = 0;
  p.x_hi = 100;
  return p;
}

std::string opt(const std::string& s) { return s.empty() ? "unknown" : s; }

std::string fixed_or(double v, int decimals, const std::string& unit) {
  return std::isfinite(v) ? num(v, decimals) + unit : "n/a";
}

// Stance phases of one side as bar segments: the insole sub-phases when the
// session has them, else stance and swing from the kinematics.
std::vector<svg::PhaseRow> phase_rows(const Condition& c, const Sides& sd, const std::string& prefix) {
  std::vector<svg::PhaseRow> rows;
  for (int k = 0; k < 2; ++k) {
    const auto& m = c.side[k == 0 ? sd.first : sd.second];
    svg::PhaseRow kin{prefix + sd.label[k] + ", kinematics",
                      {{"stance", m.stance_pct_kinematics.mean, "#3b75af"}, {"swing", m.swing_pct_kinematics.mean, "#f5a05a"}}};
    rows.push_back(kin);
    if (m.loading_response_pct.n > 0) {
      rows.push_back({prefix + sd.label[k] + ", insole",
                      {{"loading response", m.loading_response_pct.mean, "#7fb2dc"},
                       {"single support", m.single_support_pct.mean, "#1d4f86"},
                       {"pre-swing", m.pre_swing_pct.mean, "#a9cbe8"},
                       {"swing", m.swing_pct_insole.mean, "#f5a05a"}}});
    } else if (m.stance_pct_insole.n > 0) {
      rows.push_back({prefix + sd.label[k] + ", insole",
                      {{"stance", m.stance_pct_insole.mean, "#3b75af"}, {"swing", m.swing_pct_insole.mean, "#f5a05a"}}});
    }
  }
  return rows;
}

std::string condition_summary(const SessionAnalysis& a) {
  std::string s = "<table class=\"conditions\">\n<tr><th>condition</th><th>phase</th><th>strategy</th><th>speed [m/s]</th>"
                  "<th>support ratio</th><th>blend &#946;</th><th>time [s]</th><th>cycles (right / left)</th></tr>\n";
  for (size_t i = 0; i < a.conditions.size(); ++i) {
    const auto& c = a.conditions[i];
    s += "<tr><td><a href=\"#cond-" + std::to_string(i) + "\">" + escape(c.name) + "</a></td><td>" + escape(c.phase) +
         "</td><td>" + escape(c.strategy) + "</td><td class=\"num\">" + fixed_or(c.speed_mps, 2, "") +
         "</td><td class=\"num\">" + fixed_or(c.support_ratio, 2, "") + "</td><td class=\"num\">" +
         fixed_or(c.beta, 2, "") + "</td><td class=\"num\">" + num(c.start_s, 1) + " \u2013 " + num(c.end_s, 1) +
         "</td><td class=\"num\">" + std::to_string(c.side[0].cycles) + " / " + std::to_string(c.side[1].cycles) +
         "</td></tr>\n";
  }
  return s + "</table>\n";
}

struct MetricRow {
  const char* key;
  const char* label;
  int decimals;
  MeanSd analysis::SideMetrics::*field;
};

const MetricRow kSideRows[] = {
    {"hip_rom_deg", "hip flexion ROM [deg]", 1, &analysis::SideMetrics::hip_rom_deg},
    {"knee_rom_deg", "knee flexion ROM [deg]", 1, &analysis::SideMetrics::knee_rom_deg},
    {"stance_pct_kinematics", "stance, kinematics [% cycle]", 1, &analysis::SideMetrics::stance_pct_kinematics},
    {"swing_pct_kinematics", "swing, kinematics [% cycle]", 1, &analysis::SideMetrics::swing_pct_kinematics},
    {"stance_pct_insole", "stance, insole [% cycle]", 1, &analysis::SideMetrics::stance_pct_insole},
    {"swing_pct_insole", "swing, insole [% cycle]", 1, &analysis::SideMetrics::swing_pct_insole},
    {"loading_response_pct", "loading response [% cycle]", 1, &analysis::SideMetrics::loading_response_pct},
    {"single_support_pct", "single support [% cycle]", 1, &analysis::SideMetrics::single_support_pct},
    {"pre_swing_pct", "pre-swing [% cycle]", 1, &analysis::SideMetrics::pre_swing_pct},
    {"knee_velocity_midstance_degps", "knee velocity, mid-stance [deg/s]", 1,
     &analysis::SideMetrics::knee_velocity_midstance_degps},
    {"knee_velocity_preswing_degps", "knee velocity, pre-swing [deg/s]", 1,
     &analysis::SideMetrics::knee_velocity_preswing_degps},
};

std::string metrics_table(const Condition& c, const Sides& sd) {
  std::string s = "<table class=\"metrics\">\n<tr><th>metric</th><th>" + escape(sd.label[0]) + "</th><th>" +
                  escape(sd.label[1]) + "</th></tr>\n";
  s += "<tr><td>gait cycles</td>";
  for (int k = 0; k < 2; ++k) {
    const int n = c.side[k == 0 ? sd.first : sd.second].cycles;
    s += "<td class=\"num metric\" data-condition=\"" + escape(c.name) + "\" data-metric=\"cycles\" data-side=\"" +
         sd.key[k] + "\" data-mean=\"" + std::to_string(n) + "\" data-sd=\"\" data-n=\"" + std::to_string(n) + "\">" +
         std::to_string(n) + "</td>";
  }
  s += "</tr>\n";
  for (const auto& row : kSideRows) {
    s += "<tr><td>" + escape(row.label) + "</td>";
    for (int k = 0; k < 2; ++k)
      s += html::metric_cell(c.side[k == 0 ? sd.first : sd.second].*row.field, row.decimals, row.key, sd.key[k], c.name);
    s += "</tr>\n";
  }
  struct One {
    const char* key;
    const char* label;
    int decimals;
    const MeanSd& v;
  };
  const One ones[] = {
      {"stance_asymmetry_pct_kinematics", "stance asymmetry, kinematics [%]", 1, c.stance_asymmetry_pct_kinematics},
      {"stance_asymmetry_pct_insole", "stance asymmetry, insole [%]", 1, c.stance_asymmetry_pct_insole},
      {"com_peak_difference_norm", "CoM height / H, first minus second peak [1]", 4, c.com_peak_difference_norm},
      {"com_range_mm", "CoM height range per cycle [mm]", 1, c.com_range_mm},
      {"estimation_rmse_mm", "estimation RMSE vs truth [mm]", 2, c.estimation_rmse_mm},
  };
  s += "<tr><th>both sides</th><th colspan=\"2\"></th></tr>\n";
  const auto row = [&](const std::string& label, std::string cell) {
    cell.insert(3, " colspan=\"2\"");  // after "<td"
    s += "<tr><td>" + escape(label) + "</td>" + cell + "</tr>\n";
  };
  for (const auto& o : ones) row(o.label, html::metric_cell(o.v, o.decimals, o.key, "both", c.name));
  row("estimation max error vs truth [mm]",
      html::value_cell(c.estimation_max_error_mm, 2, "estimation_max_error_mm", "both", c.name));
  row("predicted cycles", html::value_cell(c.predictions, 0, "predictions", "both", c.name));
  return s + "</table>\n";
}

std::string lift_figure(const LiftTrace& tr, size_t index) {
  svg::PlotSpec p;
  p.id = "fig-" + std::to_string(index) + "-lift";
  p.kind = "lift";
  p.title = "Lift position against the prediction, " + tr.condition;
  p.y_label = "height [m]";
  p.width = 940;
  p.height = 300;
  p.x_lo = tr.start_s;
  p.x_hi = tr.end_s;
  std::vector<double> pred = tr.predicted_m;
  const bool shifted = std::isfinite(tr.offset_m);
  if (shifted)
    for (double& v : pred) v += tr.offset_m;
  std::vector<svg::Series> series = {
      // Commanded under measured: with a small following error they overlap,
      // and the measured one is what the subject felt.
      {"commanded (BWS_LIFT_CMD)", tr.commanded_t_s, tr.commanded_m, {}, "#2ca02c", false},
      {"measured (BWS_LIFT_STATE)", tr.measured_t_s, tr.measured_m, {}, "#1f77b4", false},
      {"predicted CoM (BWS_COM_PREDICTION)", tr.predicted_t_s, pred, {}, "#d62728", true},
  };
  const std::string caption =
      "A " + num(tr.end_s - tr.start_s, 1) + " s window in the middle of " + tr.condition + ", " +
      std::to_string(tr.predictions) + " predicted cycles. " +
      (shifted ? "The prediction (CoM height) is drawn shifted by " + num(tr.offset_m, 3) +
                     " m, the mean difference to the command over the window (harness length between CoM and "
                     "attachment), so the shapes compare on one axis."
               : "No prediction or no command in the window: nothing to align.");
  return html::figure(svg::time_series(p, series), caption);
}

std::string condition_of(const SessionAnalysis& a, double t) {
  for (const auto& c : a.conditions)
    if (t >= c.start_s && t <= c.end_s) return c.name;
  return "";
}

std::string safety_table(const SessionAnalysis& a) {
  if (a.safety.empty()) return "<p class=\"muted\" id=\"safety-none\">No safety state transitions in this session.</p>\n";
  std::string s = "<table class=\"safety\">\n<tr><th>time [s]</th><th>condition</th><th>from</th><th>to</th><th>cause</th>"
                  "<th>text</th></tr>\n";
  for (const auto& e : a.safety)
    s += "<tr><td class=\"num\">" + num(e.t_s, 3) + "</td><td>" + escape(condition_of(a, e.t_s)) + "</td><td>" +
         escape(e.from) + "</td><td>" + escape(e.to) + "</td><td>" + escape(e.cause) + "</td><td>" + escape(e.text) +
         "</td></tr>\n";
  return s + "</table>\n";
}

}  // namespace

SessionContext read_session_context(const SessionAnalysis& a) {
  SessionContext ctx;
  if (a.session_dir.empty()) {
    ctx.notes.push_back("the analysis names no session folder: software, model and lift trajectory not shown");
    return ctx;
  }
  const fs::path dir = a.session_dir;
  const fs::path manifest = dir / "manifest.json";
  require_regular_file(manifest.string(), manifest.string());
  std::ifstream in(manifest);
  if (!in) {
    ctx.notes.push_back(manifest.string() + ": not found: software and model not shown");
  } else {
    try {
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      strict_json::require_shallow(text, manifest.string());
      const auto m = nlohmann::json::parse(text);
      if (m.contains("software") && m["software"].is_object())
        ctx.software = m["software"].value("name", std::string("bws")) + " " + m["software"].value("version", std::string("?"));
      if (m.contains("model") && m["model"].is_object()) ctx.model = m["model"].value("id", std::string());
    } catch (const nlohmann::json::exception& e) {
      ctx.notes.push_back(manifest.string() + ": not valid JSON (" + e.what() + "): software and model not shown");
    } catch (const Error& e) {
      ctx.notes.push_back(std::string(e.what()) + ": software and model not shown");
    }
  }
  const fs::path log = dir / "events.lcmlog";
  const auto windows = representative_windows(a);
  if (windows.empty()) return ctx;
  if (!fs::exists(log)) {
    ctx.notes.push_back(log.string() + ": not found: lift trajectory not shown");
    return ctx;
  }
  ctx.lift = read_lift_traces(log.string(), windows);
  return ctx;
}

std::string render_session(const SessionAnalysis& a, const SessionContext& ctx) {
  const Sides sd = sides_of(a);
  std::string b = "<h1>Session " + escape(a.session_id) + "</h1>\n";
  b += "<dl class=\"header\">\n";
  const auto item = [&](const std::string& k, const std::string& v) {
    b += "<dt>" + escape(k) + "</dt><dd data-field=\"" + escape(k) + "\">" + escape(v) + "</dd>\n";
  };
  item("subject", opt(a.subject));
  item("body height", fixed_or(a.body_height_m, 2, " m"));
  item("mass", fixed_or(a.mass_kg, 1, " kg"));
  item("paretic side", opt(a.paretic_side));
  item("Lovett level", opt(a.lovett));
  item("protocol", a.protocol.empty() ? "none (bws simulate)" : a.protocol);
  item("outcome", opt(a.outcome));
  item("software", opt(ctx.software));
  item("model", ctx.model.empty() ? "none" : ctx.model);
  item("conditions", std::to_string(a.conditions.size()));
  b += "</dl>\n";

  std::vector<std::string> notes = a.issues;
  notes.insert(notes.end(), ctx.notes.begin(), ctx.notes.end());
  notes.insert(notes.end(), ctx.lift.issues.begin(), ctx.lift.issues.end());
  if (!notes.empty()) {
    b += "<h3>Data issues</h3>\n<ul class=\"issues\">\n";
    // A badly damaged log can give one issue per event: list the first ones
    // and the count, so the page stays readable and small.
    constexpr size_t kMaxIssues = 20;
    for (size_t i = 0; i < notes.size() && i < kMaxIssues; ++i) b += "<li>" + escape(notes[i]) + "</li>\n";
    if (notes.size() > kMaxIssues)
      b += "<li>\u2026 and " + std::to_string(notes.size() - kMaxIssues) + " more (" + std::to_string(notes.size()) +
           " in all)</li>\n";
    b += "</ul>\n";
  }

  b += "<h2 id=\"overview\">Conditions</h2>\n" + condition_summary(a);
  if (!a.conditions.empty()) {
    std::vector<svg::Series> com;
    std::vector<svg::PhaseRow> rows;
    for (size_t i = 0; i < a.conditions.size(); ++i) {
      const auto& c = a.conditions[i];
      com.push_back(curve_series(c.name, c.com_height_norm, kPalette[i % 10], false));
      for (auto& r : phase_rows(c, sd, c.name + ": ")) {
        if (r.label.find(", kinematics") != std::string::npos) rows.push_back(r);
      }
    }
    auto cs = cycle_spec("fig-overview-com", "com-overview", "CoM height / body height, all conditions", "CoM height / H");
    cs.width = 560;
    cs.height = 340;
    svg::PlotSpec ps;
    ps.id = "fig-overview-phases";
    ps.kind = "phases-overview";
    ps.title = "Stance and swing per side, all conditions (kinematics)";
    ps.width = 560;
    ps.height = static_cast<int>(std::max<size_t>(rows.size(), 2) * 24 + 96);
    b += "<div class=\"figures\">\n" +
         html::figure(svg::line_plot(cs, com), "Mean over the non-paretic side's cycles; one line per condition.") +
         html::figure(svg::phase_bars(ps, rows), "Mean stance and swing share of the gait cycle (like the paper's Fig. 7).") +
         "</div>\n";
  }

  for (size_t i = 0; i < a.conditions.size(); ++i) {
    const auto& c = a.conditions[i];
    const auto& p = c.side[sd.first];
    const auto& q = c.side[sd.second];
    const std::string id = "fig-" + std::to_string(i);
    b += "<section class=\"condition\" id=\"cond-" + std::to_string(i) + "\" data-condition=\"" + escape(c.name) + "\">\n";
    b += "<h2>" + escape(c.name) + "</h2>\n<p>" + escape(c.strategy) + ", " + fixed_or(c.speed_mps, 2, " m/s") +
         ", support ratio " + fixed_or(c.support_ratio, 2, "") + ", blend " + fixed_or(c.beta, 2, "") + "; " +
         num(c.start_s, 1) + " \u2013 " + num(c.end_s, 1) + " s (phase " + escape(c.phase) + ")</p>\n";
    const std::vector<svg::Series> hip = {curve_series(sd.label[0], p.hip_flexion_deg, kParetic),
                                          curve_series(sd.label[1], q.hip_flexion_deg, kNonParetic)};
    const std::vector<svg::Series> knee = {curve_series(sd.label[0], p.knee_flexion_deg, kParetic),
                                           curve_series(sd.label[1], q.knee_flexion_deg, kNonParetic)};
    const std::vector<svg::Series> com = {curve_series("CoM height / H", c.com_height_norm, "#2ca02c")};
    svg::PlotSpec ps;
    ps.id = id + "-phases";
    ps.kind = "phases";
    ps.title = "Gait phases per side";
    const auto rows = phase_rows(c, sd, "");
    ps.height = static_cast<int>(std::max<size_t>(rows.size(), 2) * 30 + 96);
    b += "<div class=\"figures\">\n";
    b += html::figure(svg::line_plot(cycle_spec(id + "-hip", "joint-hip", "Hip flexion, mean \u00b1 SD", "hip flexion [deg]"), hip),
                      "Hip flexion over the gait cycle per side; band: \u00b1 1 SD over cycles (the paper's Fig. 8).");
    b += html::figure(svg::line_plot(cycle_spec(id + "-knee", "joint-knee", "Knee flexion, mean \u00b1 SD", "knee flexion [deg]"), knee),
                      "Knee flexion over the gait cycle per side; band: \u00b1 1 SD over cycles (the paper's Fig. 8).");
    b += html::figure(svg::line_plot(cycle_spec(id + "-com", "com-height", "CoM height / body height, mean \u00b1 SD", "CoM height / H"), com),
                      "Pelvis-centre height from BWS_TRUTH over the non-paretic side's cycles (the paper's Fig. 6 and 8).");
    b += html::figure(svg::phase_bars(ps, rows),
                      "Share of the gait cycle in each phase, mean over cycles (the paper's Fig. 7).");
    for (const auto& tr : ctx.lift.traces)
      if (tr.condition == c.name) b += lift_figure(tr, i);
    b += "</div>\n<h3>Metrics</h3>\n" + metrics_table(c, sd);
    if (!c.safety.empty())
      b += "<p>" + std::to_string(c.safety.size()) + " safety transitions in this condition (see Safety events).</p>\n";
    b += "</section>\n";
  }

  b += "<h2 id=\"safety\">Safety events</h2>\n" + safety_table(a);
  b += "<p class=\"muted\">Generated by bws report from " + escape(a.session_dir.empty() ? a.session_id : a.session_dir) +
       ".</p>\n";
  return html::page("bws report: " + a.session_id, b);
}

}  // namespace bws::report
