#pragma once
// One real session for the analysis tests, made once per test process by the
// real `bws run --sim` with tests/analysis/two_conditions.lua (constant BWS,
// then VCHA, 10 captured cycles each at 0.8 m/s), plus a CSV reader so the
// tests can recompute metrics from the session's csv/ files on their own.
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "../integration/cli_runner.hpp"

namespace bws_analysis_test {

namespace fs = std::filesystem;

inline fs::path source_dir() { return fs::path(std::getenv("BWS_SOURCE_DIR")); }

// Removes the test's temporary folders when the process ends (a session is ~17 MB).
struct Scratch {
  std::vector<fs::path> dirs;
  ~Scratch() {
    std::error_code ec;
    for (const auto& d : dirs) fs::remove_all(d, ec);
  }
};
inline fs::path scratch_dir(const std::string& name) {
  static Scratch scratch;
  scratch.dirs.push_back(bws_cli::fresh_dir(name));
  return scratch.dirs.back();
}

// A session of the protocol with this seed; empty (and a gtest failure) when the run failed.
inline fs::path run_session(const std::string& name, int seed) {
  const fs::path out = scratch_dir(name);
  const bws_cli::CliResult r =
      bws_cli::run("run " + (source_dir() / "tests/analysis/two_conditions.lua").string() + " --sim --subject " +
                   (source_dir() / "protocols/subjects/sim-hemi-01.json").string() + " --seed " +
                   std::to_string(seed) + " --out " + out.string());
  if (r.code != 0) {
    ADD_FAILURE() << "bws run failed (" << r.code << "): " << r.err << r.out;
    return fs::path();
  }
  return fs::path(bws_cli::last_line(r.out));
}

// The session folder, made once per process.
inline const fs::path& session() {
  static const fs::path dir = run_session("analysis_session", 1);
  return dir;
}
// A second session of the same subject and protocol (another seed), made on first use.
inline const fs::path& second_session() {
  static const fs::path dir = run_session("analysis_session_2", 2);
  return dir;
}

// A session CSV: header names and rows of numbers (text cells become NaN).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  size_t col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

inline Table read_csv(const fs::path& file) {
  Table t;
  std::istringstream in(bws_cli::slurp(file));
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    return cells;
  };
  std::getline(in, line);
  t.header = split(line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (const auto& c : split(line)) {
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      row.push_back(end == c.c_str() + c.size() && !c.empty() ? v : NAN);
    }
    t.rows.push_back(row);
  }
  return t;
}

inline double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}

}  // namespace bws_analysis_test
