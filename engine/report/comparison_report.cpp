// The comparison report (`bws analyze ... --by`): the sessions compared, then
// per stratum and metric the one-way ANOVA table and a bar chart of the group
// means ± SD.
#include <cmath>

#include "report/html.hpp"
#include "report/report.hpp"
#include "report/svg.hpp"

namespace bws::report {
namespace {

using svg::escape;
using svg::num;

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

// Decimals by unit: angles and mm to 0.1, % to 0.1, normalised heights to 1e-4.
int decimals_for(const std::string& unit) { return unit == "1" ? 4 : unit == "mm" || unit == "deg" || unit == "%" ? 1 : 2; }

std::string p_text(double p) {
  if (!std::isfinite(p)) return "n/a";
  return p < 0.001 ? "< 0.001" : num(p, 3);
}

std::string anova_table(const analysis::AnovaResult& t, const std::string& stratum) {
  const int d = decimals_for(t.unit);
  std::string s = "<table class=\"anova\" data-metric=\"" + escape(t.metric) + "\" data-stratum=\"" + escape(stratum) +
                  "\">\n<tr><th>group</th><th>mean \u00b1 SD [" + escape(t.unit) + "]</th><th>subjects</th></tr>\n";
  for (const auto& g : t.groups) {
    std::string cell = html::metric_cell(g.value, d, t.metric, g.level, stratum);
    s += "<tr><td>" + escape(g.level) + "</td>" + cell + "<td class=\"num\">" + std::to_string(g.subjects) + "</td></tr>\n";
  }
  s += "<tr><th>one-way ANOVA</th><td colspan=\"2\" class=\"anova-result\" data-f=\"" +
       (std::isfinite(t.f) ? num(t.f, 9) : std::string()) + "\" data-p=\"" +
       (std::isfinite(t.p) ? num(t.p, 9) : std::string()) + "\">F(" + std::to_string(t.df_between) + ", " +
       std::to_string(t.df_within) + ") = " + (std::isfinite(t.f) ? num(t.f, 2) : "n/a") + ", p " +
       (std::isfinite(t.p) && t.p < 0.001 ? "" : "= ") + p_text(t.p) + "; replicates: " + escape(t.replicates) +
       "</td></tr>\n";
  return s + "</table>\n";
}

}  // namespace

std::string render_comparison(const analysis::Comparison& cmp) {
  std::string b = "<h1>Comparison by " + escape(join(cmp.by, ", ")) + "</h1>\n";
  b += "<p>" + std::to_string(cmp.sessions.size()) + " sessions; the first key is the factor compared" +
       (cmp.by.size() > 1 ? ", the others stratify" : "") +
       ". Replicates are per-subject means where each group has two or more subjects, otherwise cycles.</p>\n";
  b += "<h2 id=\"sessions\">Sessions</h2>\n<table class=\"sessions\">\n<tr><th>session</th><th>subject</th>"
       "<th>paretic side</th><th>Lovett</th><th>protocol</th><th>outcome</th><th>conditions</th></tr>\n";
  for (const auto& s : cmp.sessions) {
    std::vector<std::string> names;
    for (const auto& c : s.conditions) names.push_back(c.name);
    b += "<tr><td>" + escape(s.session_id) + "</td><td>" + escape(s.subject) + "</td><td>" + escape(s.paretic_side) +
         "</td><td>" + escape(s.lovett) + "</td><td>" + escape(s.protocol) + "</td><td>" + escape(s.outcome) +
         "</td><td>" + escape(join(names, ", ")) + "</td></tr>\n";
  }
  b += "</table>\n";
  static const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};
  for (size_t si = 0; si < cmp.strata.size(); ++si) {
    const auto& st = cmp.strata[si];
    const std::string label = st.label.empty() ? "all" : st.label;
    b += "<section class=\"stratum\" id=\"stratum-" + std::to_string(si) + "\" data-stratum=\"" + escape(st.label) +
         "\">\n<h2>Stratum: " + escape(label) + "</h2>\n";
    if (st.tests.empty()) b += "<p class=\"muted\">No metric could be compared in this stratum.</p>\n";
    for (size_t ti = 0; ti < st.tests.size(); ++ti) {
      const auto& t = st.tests[ti];
      svg::PlotSpec p;
      p.id = "fig-s" + std::to_string(si) + "-m" + std::to_string(ti);
      p.kind = "anova-bars";
      p.title = t.metric;
      p.y_label = t.metric + " [" + t.unit + "]";
      p.x_label = cmp.by.empty() ? "" : cmp.by.front();
      p.width = 360;
      p.height = 260;
      std::vector<svg::BarGroup> groups;
      for (const auto& g : t.groups) groups.push_back({g.level, {g.value.mean}, {g.value.sd}});
      const std::string bars = svg::bar_chart(p, {"mean \u00b1 SD"}, {kColors[ti % 6]}, groups);
      b += "<h3>" + escape(t.metric) + "</h3>\n<div class=\"figures\">\n" +
           html::figure(bars, "Group means with \u00b1 1 SD error bars; " + label + ".") + "<div>" + anova_table(t, st.label) +
           "</div>\n</div>\n";
    }
    b += "</section>\n";
  }
  return html::page("bws comparison: " + join(cmp.by, ", "), b);
}

}  // namespace bws::report
