// bws report SESSION|ANALYSIS.json [--out FILE.html] (docs/report.md).
//   SESSION        a session folder: analysed (engine/analysis), then rendered
//   ANALYSIS.json  a `bws analyze` file: a session analysis or a comparison,
//                  told apart by its "format" key
// Writes one self-contained HTML file (default SESSION/report.html, or the
// JSON file's name with .html next to it) and prints its path.
#include "app/cli.hpp"
#include "core/strict_json.hpp"
#include "core/input_file.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"

#include <iterator>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#ifdef BWS_REPORT_WITH_ANALYSIS
#include "analysis/compare.hpp"
#include "analysis/session_analysis.hpp"
#include "report/report.hpp"
#endif

namespace bws::app {
namespace {

namespace fs = std::filesystem;

// Through a temporary file and rename: an interrupted run never leaves half a
// report where a complete one was.
void write_file(const fs::path& out, const std::string& text) {
  const fs::path tmp = out.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw Error(out.string() + ": cannot write the report (cannot create " + tmp.string() + ")");
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error(out.string() + ": cannot write the report (write failed, disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, out, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(out.string() + ": cannot write the report (" + ec.message() + ")");
  }
}

}  // namespace

int cmd_report(const std::vector<std::string>& argv) {
  const Args args("report",
                  "Writes a self-contained HTML report (inline SVG plots, no scripts, no external files).\n"
                  "SESSION: a session folder, analysed first (as bws analyze does). ANALYSIS.json: a file\n"
                  "from bws analyze, either one session's analysis or a comparison across sessions (ANOVA\n"
                  "tables and bar charts). Prints the path written. docs/report.md lists the contents.",
                  {{"out", "FILE.html", "where to write the report", "SESSION/report.html or ANALYSIS.html"}},
                  {"SESSION|ANALYSIS.json"}, argv);
  if (args.print_help_if_requested()) return 0;
  const fs::path input = args.positional(0);
  if (!fs::exists(input)) throw Error(input.string() + ": no such session folder or analysis file");
  const bool is_session = fs::is_directory(input);
  fs::path out = args.has("out") ? fs::path(args.str("out"))
                                 : (is_session ? input / "report.html" : fs::path(input).replace_extension(".html"));
  if (!is_session && fs::absolute(out).lexically_normal() == fs::absolute(input).lexically_normal())
    throw UsageError("report: --out " + out.string() + " would overwrite the analysis file");
#ifdef BWS_REPORT_WITH_ANALYSIS
  std::string html;
  if (is_session) {
    const analysis::SessionAnalysis a = analysis::analyze_session(input.string());
    html = report::render_session(a, report::read_session_context(a));
  } else {
    require_regular_file(input.string(), input.string());
    std::ifstream in(input);
    if (!in) throw Error(input.string() + ": cannot open");
    nlohmann::json j;
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    strict_json::require_shallow(text, input.string());
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw Error(input.string() + ": not valid JSON (" + e.what() + ")");
    }
    const std::string format = j.is_object() && j.contains("format") && j["format"].is_string() ? j["format"].get<std::string>() : "";
    if (format == "bws-analysis/1") {
      const analysis::SessionAnalysis a = analysis::session_from_json(j, input.string());
      html = report::render_session(a, report::read_session_context(a));
    } else if (format.rfind("bws-comparison/", 0) == 0) {
      html = report::render_comparison(analysis::comparison_from_json(j, input.string()));
    } else {
      throw Error(input.string() + ": \"format\" is " + (format.empty() ? std::string("missing") : "'" + format + "'") +
                  ", expected \"bws-analysis/1\" (one session) or \"bws-comparison/1\" (bws analyze --by)");
    }
  }
  write_file(out, html);
  std::printf("%s\n", fs::absolute(out).lexically_normal().c_str());
  return 0;
#else
  (void)out;
  throw Error("this bws was built without engine/analysis, so it cannot read " + input.string());
#endif
}

}  // namespace bws::app
