#include "datasets/csv_table.hpp"
#include "core/input_file.hpp"

#include "core/error.hpp"
#include "core/text.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <istream>

namespace bws::datasets {
namespace {

std::vector<std::string> split(const std::string& s, char separator) {
  std::vector<std::string> out;
  size_t start = 0;
  for (;;) {
    const size_t at = s.find(separator, start);
    out.push_back(s.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return out;
    start = at + 1;
  }
}

// How the header separates its cells: a comma; a semicolon in a header
// without commas, as a spreadsheet saves "CSV" where the comma is the
// decimal mark (German, French, Dutch... settings), its numbers then written
// with decimal commas; a tab in a header without either (a spreadsheet's
// tab-delimited text).
struct Separators {
  char cell = ',';
  bool decimal_comma = false;
};
Separators separators_of(const std::string& header) {
  if (header.find(',') != std::string::npos) return {};
  if (header.find(';') != std::string::npos) return {';', true};
  if (header.find('\t') != std::string::npos) return {'\t', false};
  return {};
}

// One line of an OpenSim table: cells between tabs (OpenSim 4 pads numbers
// with spaces inside them), or, for a file whose names line has no tab,
// between runs of blanks. Trailing empty cells (a tab at the end of a line)
// are dropped.
std::vector<std::string> opensim_cells(const std::string& line, bool tabs) {
  std::vector<std::string> out;
  if (tabs) {
    size_t start = 0;
    for (;;) {
      const size_t tab = line.find('\t', start);
      out.push_back(trim(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start)));
      if (tab == std::string::npos) break;
      start = tab + 1;
    }
    while (!out.empty() && out.back().empty()) out.pop_back();
  } else {
    size_t i = 0;
    while ((i = line.find_first_not_of(" \t", i)) != std::string::npos) {
      const size_t end = line.find_first_of(" \t", i);
      out.push_back(line.substr(i, end == std::string::npos ? std::string::npos : end - i));
      i = end;
    }
  }
  return out;
}

// A file cut off inside its last row (file line n): noted in t.warnings, and
// the caller leaves the row out (core/input_file.hpp).
bool cut_off(const std::istream& in, const std::vector<std::string>& cells, CsvTable& t, long n) {
  if (!is_cut_off_last_row(in.eof(), cells, t.header.size(), t.rows.empty() ? nullptr : &t.rows.back())) return false;
  t.warnings.push_back(cut_off_row_warning(t.path, n));
  return true;
}

}  // namespace

size_t CsvTable::column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  throw Error(where(path, header_line, "missing column '" + name + "' (header: " + names_summary(header) + ")"));
}

std::string names_summary(const std::vector<std::string>& names) {
  std::string have;
  for (size_t i = 0; i < names.size() && i < 12; ++i) have += (i ? "," : "") + names[i];
  if (names.size() > 12) have += ",...";
  return have;
}

bool CsvTable::has_column(const std::string& name) const { return count(name) > 0; }

size_t CsvTable::count(const std::string& name) const {
  size_t n = 0;
  for (const auto& h : header) n += h == name ? 1 : 0;
  return n;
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
    throw Error(where(path, line[row], "column '" + header[col] + "': '" + excerpt(cell) + "' is not a number"));
  // No quantity these tables carry is infinite; an "inf" is damage, and
  // downstream it would pass every ordering and range check (inf > t).
  if (std::isinf(v))
    throw Error(where(path, line[row], "column '" + header[col] + "': '" + excerpt(cell) + "' is not a finite number"));
  return v;
}

std::vector<double> CsvTable::numbers(const std::string& name, bool allow_empty) const {
  const size_t c = column(name);
  std::vector<double> v(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) v[r] = number(r, c, allow_empty);
  return v;
}

namespace {
// A table's first line: UTF-16 refused by name, a UTF-8 byte-order mark dropped.
void first_line(const std::string& path, std::string& s) {
  if (const std::string why = utf16_refusal(s); !why.empty()) throw Error(where(path, 1, why));
  drop_utf8_bom(s);
}
}  // namespace

CsvTable read_csv(const std::string& path, const std::string& comment_prefix) {
  require_regular_file(path, path);
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open (missing or unreadable)");
  CsvTable t;
  t.path = path;
  std::string s;
  long n = 0;
  Separators sep;
  while (std::getline(in, s)) {
    ++n;
    if (n == 1) first_line(path, s);
    s = trim(s);
    if (s.empty() || (!comment_prefix.empty() && s.compare(0, comment_prefix.size(), comment_prefix) == 0)) continue;
    if (t.header.empty()) sep = separators_of(s);
    std::vector<std::string> cells = split(s, sep.cell);
    for (auto& c : cells) {
      c = trim(c);
      if (sep.decimal_comma && !t.header.empty()) std::replace(c.begin(), c.end(), ',', '.');
    }
    if (t.header.empty()) {
      for (size_t i = 0; i < cells.size(); ++i)
        for (size_t j = 0; j < i; ++j)
          if (cells[i] == cells[j]) throw Error(where(path, n, "column '" + cells[i] + "' appears twice in the header"));
      t.header = std::move(cells);
      t.header_line = n;
      continue;
    }
    if (cut_off(in, cells, t, n)) continue;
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

bool is_opensim_table(const std::string& path) {
  std::ifstream in(path);
  std::string s;
  for (int n = 0; n < 200 && std::getline(in, s); ++n) {
    if (n == 0) drop_utf8_bom(s);
    if (trim(s) == "endheader") return true;
  }
  return false;
}

OpenSimTable read_opensim_table(const std::string& path) {
  require_regular_file(path, path);
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open (missing or unreadable)");
  OpenSimTable o;
  CsvTable& t = o.table;
  t.path = path;
  std::string s;
  long n = 0;
  bool in_header = true, tabs = true;
  while (std::getline(in, s)) {
    ++n;
    if (n == 1) first_line(path, s);
    const std::string line = trim(s, " \r");
    if (in_header) {
      const std::string l = trim(line);
      if (l == "endheader") {
        in_header = false;
        continue;
      }
      // OpenSim 4 writes key=value; the SIMM layout "datacolumns 165".
      const size_t eq = l.find('='), blank = l.find_first_of(" \t");
      if (eq != std::string::npos) o.keys[trim(l.substr(0, eq))] = trim(l.substr(eq + 1));
      else if (blank != std::string::npos) o.keys[l.substr(0, blank)] = trim(l.substr(blank + 1));
      continue;
    }
    if (trim(line).empty()) continue;
    if (t.header.empty()) {
      tabs = line.find('\t') != std::string::npos;
      t.header = opensim_cells(line, tabs);
      t.header_line = n;
      continue;
    }
    std::vector<std::string> cells = opensim_cells(line, tabs);
    if (cut_off(in, cells, t, n)) continue;
    if (cells.size() != t.header.size())
      throw Error(where(path, n, "row has " + std::to_string(cells.size()) + " cells, the names line (line " +
                                     std::to_string(t.header_line) + ") has " + std::to_string(t.header.size())));
    t.rows.push_back(std::move(cells));
    t.line.push_back(n);
  }
  if (in_header) throw Error(path + ": no 'endheader' line: not an OpenSim .sto/.mot table");
  if (t.header.empty()) throw Error(where(path, n, "no line of column names after 'endheader'"));
  if (t.rows.empty()) throw Error(where(path, t.header_line, "column names only, no data rows"));
  return o;
}

void require_increasing(const CsvTable& t, const std::string& name, const std::vector<double>& v) {
  for (size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1]))
      throw Error(where(t.path, t.line[i], "column '" + name + "' is not increasing (" + std::to_string(v[i - 1]) +
                                               " then " + std::to_string(v[i]) + ")"));
}

std::vector<double> CsvTable::joint_angles_deg(const std::string& name, double to_degrees) const {
  std::vector<double> deg = numbers(name, true);
  for (size_t i = 0; i < deg.size(); ++i) {
    deg[i] *= to_degrees;
    if (std::abs(deg[i]) > 180.0) {  // NaN (an unusable sample) passes
      char buf[200];
      if (to_degrees == 1.0)
        std::snprintf(buf, sizeof buf, "column '%s': %g is not a joint angle in degrees (outside -180..180)",
                      name.c_str(), deg[i]);
      else
        std::snprintf(buf, sizeof buf, "column '%s': %g (%g deg) is not a joint angle (outside -180..180 deg)",
                      name.c_str(), deg[i] / to_degrees, deg[i]);
      throw Error(where(path, line[i], buf));
    }
  }
  return deg;
}

}  // namespace bws::datasets
