// bws_report_fixture OUTDIR: writes the synthetic session (manifest + log),
// its report OUTDIR/session/report.html, a comparison report
// OUTDIR/comparison.html, and OUTDIR/expected.json: what report_page.py must
// find in the pages as Chromium renders them (title, figures per kind, every
// metric value from the analysis).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "report/fixture.hpp"
#include "report/report.hpp"

namespace fs = std::filesystem;
using bws::analysis::MeanSd;

namespace {

nlohmann::json value(const MeanSd& v) {
  nlohmann::json j;
  j["mean"] = std::isfinite(v.mean) ? nlohmann::json(v.mean) : nlohmann::json();
  j["sd"] = std::isfinite(v.sd) ? nlohmann::json(v.sd) : nlohmann::json();
  j["n"] = v.n;
  return j;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error(p.string() + ": cannot write");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: bws_report_fixture OUTDIR\n");
    return 2;
  }
  const fs::path out = argv[1];
  const fs::path session = out / "session";
  fs::create_directories(session);
  write(session / "manifest.json",
        R"({"format": "bws-session/1", "software": {"name": "bws", "version": "0.0.0-test"}, "model": {"id": "test@sha256:0"}})");
  bws::test::write_log((session / "events.lcmlog").string());

  const auto a = bws::test::make_analysis(session.string());
  write(session / "report.html", bws::report::render_session(a, bws::report::read_session_context(a)));
  const auto c = bws::test::make_comparison();
  write(out / "comparison.html", bws::report::render_comparison(c));

  nlohmann::json e;
  e["session"]["file"] = (session / "report.html").string();
  e["session"]["title"] = "bws report: " + a.session_id;
  e["session"]["figures"] = {{"joint-hip", 2},  {"joint-knee", 2},    {"com-height", 2},     {"phases", 2},
                             {"lift", 1},       {"com-overview", 1}, {"phases-overview", 1}};
  e["session"]["header"] = {{"subject", a.subject}, {"paretic side", a.paretic_side}, {"outcome", a.outcome},
                            {"software", "bws 0.0.0-test"}};
  // Paretic = right = side[0] in the fixture.
  const char* keys[2] = {"paretic", "non-paretic"};
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& cond : a.conditions) {
    for (int k = 0; k < 2; ++k) {
      const auto& m = cond.side[static_cast<size_t>(k)];
      const std::pair<const char*, const MeanSd*> rows[] = {
          {"hip_rom_deg", &m.hip_rom_deg},
          {"knee_rom_deg", &m.knee_rom_deg},
          {"stance_pct_kinematics", &m.stance_pct_kinematics},
          {"swing_pct_kinematics", &m.swing_pct_kinematics},
          {"stance_pct_insole", &m.stance_pct_insole},
          {"swing_pct_insole", &m.swing_pct_insole},
          {"loading_response_pct", &m.loading_response_pct},
          {"single_support_pct", &m.single_support_pct},
          {"pre_swing_pct", &m.pre_swing_pct},
          {"knee_velocity_midstance_degps", &m.knee_velocity_midstance_degps},
          {"knee_velocity_preswing_degps", &m.knee_velocity_preswing_degps},
      };
      for (const auto& [key, v] : rows) {
        auto j = value(*v);
        j["condition"] = cond.name;
        j["metric"] = key;
        j["side"] = keys[k];
        cells.push_back(j);
      }
    }
    const std::pair<const char*, const MeanSd*> both[] = {
        {"stance_asymmetry_pct_kinematics", &cond.stance_asymmetry_pct_kinematics},
        {"stance_asymmetry_pct_insole", &cond.stance_asymmetry_pct_insole},
        {"com_peak_difference_norm", &cond.com_peak_difference_norm},
        {"com_range_mm", &cond.com_range_mm},
        {"estimation_rmse_mm", &cond.estimation_rmse_mm},
    };
    for (const auto& [key, v] : both) {
      auto j = value(*v);
      j["condition"] = cond.name;
      j["metric"] = key;
      j["side"] = "both";
      cells.push_back(j);
    }
    // Single values (no SD, no n): the page shows the number alone.
    for (const auto& [key, v] : {std::pair<const char*, double>{"estimation_max_error_mm", cond.estimation_max_error_mm},
                                 {"predictions", static_cast<double>(cond.predictions)}})
      cells.push_back({{"condition", cond.name}, {"metric", key}, {"side", "both"}, {"plain", v}});
  }
  e["session"]["metrics"] = cells;
  e["comparison"]["file"] = (out / "comparison.html").string();
  e["comparison"]["title"] = "bws comparison: strategy, speed";
  e["comparison"]["figures"] = {{"anova-bars", 4}};
  nlohmann::json groups = nlohmann::json::array();
  for (const auto& st : c.strata)
    for (const auto& t : st.tests)
      for (const auto& g : t.groups) {
        auto j = value(g.value);
        j["condition"] = st.label;  // data-condition holds the stratum in a comparison
        j["metric"] = t.metric;
        j["side"] = g.level;
        groups.push_back(j);
      }
  e["comparison"]["metrics"] = groups;
  write(out / "expected.json", e.dump(2));
  std::printf("%s\n", out.c_str());
  return 0;
}
