#include "datasets/csv_table.hpp"
#include "core/input_file.hpp"

#include "core/error.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace bws::datasets {
namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  for (;;) {
    const size_t comma = s.find(',', start);
    out.push_back(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return {};
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

}  // namespace

size_t CsvTable::column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  std::string have;
  for (size_t i = 0; i < header.size() && i < 12; ++i) have += (i ? "," : "") + header[i];
  if (header.size() > 12) have += ",...";
  throw Error(where(path, header_line, "missing column '" + name + "' (header: " + have + ")"));
}

bool CsvTable::has_column(const std::string& name) const {
  for (const auto& h : header)
    if (h == name) return true;
  return false;
}

double CsvTable::number(size_t row, size_t col, bool allow_empty) const {
  const std::string& cell = rows[row][col];
  if (cell.empty()) {
    if (allow_empty) return NAN;
    throw Error(where(path, line[row], "column '" + header[col] + "': empty cell"));
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str() || *end != '\0' || errno == ERANGE)
    throw Error(where(path, line[row], "column '" + header[col] + "': '" + cell + "' is not a number"));
  // No quantity these tables carry is infinite; an "inf" is damage, and
  // downstream it would pass every ordering and range check (inf > t).
  if (std::isinf(v))
    throw Error(where(path, line[row], "column '" + header[col] + "': '" + cell + "' is not a finite number"));
  return v;
}

std::vector<double> CsvTable::numbers(const std::string& name, bool allow_empty) const {
  const size_t c = column(name);
  std::vector<double> v(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) v[r] = number(r, c, allow_empty);
  return v;
}

CsvTable read_csv(const std::string& path, const std::string& comment_prefix) {
  require_regular_file(path, path);
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open (missing or unreadable)");
  CsvTable t;
  t.path = path;
  std::string s;
  long n = 0;
  while (std::getline(in, s)) {
    ++n;
    s = trim(s);
    if (s.empty() || (!comment_prefix.empty() && s.compare(0, comment_prefix.size(), comment_prefix) == 0)) continue;
    std::vector<std::string> cells = split(s);
    for (auto& c : cells) c = trim(c);
    if (t.header.empty()) {
      for (size_t i = 0; i < cells.size(); ++i)
        for (size_t j = 0; j < i; ++j)
          if (cells[i] == cells[j]) throw Error(where(path, n, "column '" + cells[i] + "' appears twice in the header"));
      t.header = std::move(cells);
      t.header_line = n;
      continue;
    }
    if (cells.size() != t.header.size())
      throw Error(where(path, n, "row has " + std::to_string(cells.size()) + " cells, the header has " +
                                     std::to_string(t.header.size())));
    t.rows.push_back(std::move(cells));
    t.line.push_back(n);
  }
  if (t.header.empty()) throw Error(path + ": empty file (no header)");
  if (t.rows.empty()) throw Error(where(path, t.header_line, "header only, no data rows"));
  return t;
}

void require_increasing(const CsvTable& t, const std::string& name, const std::vector<double>& v) {
  for (size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1]))
      throw Error(where(t.path, t.line[i], "column '" + name + "' is not increasing (" + std::to_string(v[i - 1]) +
                                               " then " + std::to_string(v[i]) + ")"));
}

std::vector<double> CsvTable::joint_angles_deg(const std::string& name) const {
  std::vector<double> deg = numbers(name, true);
  for (size_t i = 0; i < deg.size(); ++i)
    if (std::abs(deg[i]) > 180.0) {  // NaN (an unusable sample) passes
      char buf[160];
      std::snprintf(buf, sizeof buf, "column '%s': %g is not a joint angle in degrees (outside -180..180)",
                    name.c_str(), deg[i]);
      throw Error(where(path, line[i], buf));
    }
  return deg;
}

}  // namespace bws::datasets
