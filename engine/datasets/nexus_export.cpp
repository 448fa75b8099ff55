#include "datasets/nexus_export.hpp"

#include "core/error.hpp"
#include "core/input_file.hpp"
#include "core/text.hpp"
#include "datasets/model_output_name.hpp"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace bws::datasets {
namespace {

// The file as lines without their line ends; whether the last one ended
// with a newline (a file cut off inside its last row does not).
struct Lines {
  std::vector<std::string> text;
  bool last_has_newline = true;
};

Lines read_lines(const std::string& path, size_t max_lines = SIZE_MAX) {
  require_regular_file(path, path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open (missing or unreadable)");
  Lines l;
  std::string s;
  while (l.text.size() < max_lines && std::getline(in, s)) {
    if (!s.empty() && s.back() == '\r') s.pop_back();
    if (l.text.empty() && s.compare(0, 3, "\xEF\xBB\xBF") == 0) s.erase(0, 3);  // UTF-8 byte-order mark
    l.text.push_back(std::move(s));
    l.last_has_newline = !in.eof();
  }
  return l;
}

// The cells of a line, trimmed, trailing empty ones dropped (Nexus pads
// section names and rates with separators in some exports).
std::vector<std::string> cells_of(const std::string& line, char separator) {
  std::vector<std::string> out;
  size_t start = 0;
  for (;;) {
    const size_t at = line.find(separator, start);
    out.push_back(trim(line.substr(start, at == std::string::npos ? std::string::npos : at - start)));
    if (at == std::string::npos) break;
    start = at + 1;
  }
  while (!out.empty() && out.back().empty()) out.pop_back();
  return out;
}

// The separator of a section: a tab when its Frame line holds one.
char separator_of(const std::string& frame_line) { return frame_line.find('\t') != std::string::npos ? '\t' : ','; }

bool blank(const std::string& line) { return line.find_first_not_of(" \t,\r") == std::string::npos; }

bool positive_number(const std::string& cell, double& v) {
  errno = 0;
  char* end = nullptr;
  v = std::strtod(cell.c_str(), &end);
  return !cell.empty() && *end == '\0' && errno == 0 && std::isfinite(v) && v > 0;
}

constexpr char kLayout[] =
    "(a Vicon Nexus export section: its name alone on a line, its rate in Hz, the outputs' names, the line "
    "'Frame,Sub Frame,...', the units, then one row per frame)";

// The section whose name is on line index i (0-based); returns the index of
// the line after its last row.
size_t read_section(const std::string& path, const Lines& l, size_t i, NexusExport& x) {
  const auto& text = l.text;
  const long n = static_cast<long>(i) + 1;  // file line of the name
  if (i + 3 >= text.size())
    throw Error(where(path, n, "the file ends before the line 'Frame,Sub Frame,...' of the section named here ('" +
                                   excerpt(trim(text[i])) + "') " + kLayout));
  if (trim(text[i + 3]).compare(0, 5, "Frame") != 0)
    throw Error(where(path, n + 3, "expected the line 'Frame,Sub Frame,...' of the section named on line " +
                                       std::to_string(n) + " ('" + excerpt(trim(text[i])) + "') " + kLayout));
  const char sep = separator_of(text[i + 3]);
  NexusSection s;
  s.line = n;
  const std::vector<std::string> name = cells_of(text[i], sep);
  if (name.size() != 1) throw Error(where(path, n, "a section's name stands alone on its line; got '" + excerpt(text[i]) + "' " + kLayout));
  s.name = name[0];
  const std::vector<std::string> rate = cells_of(text[i + 1], sep);
  if (rate.size() != 1 || !positive_number(rate[0], s.rate_hz))
    throw Error(where(path, n + 1, "section '" + s.name + "': its rate '" + excerpt(text[i + 1]) +
                                       "' is not a positive number of Hz"));
  const std::vector<std::string> names = cells_of(text[i + 2], sep);
  const std::vector<std::string> components = cells_of(text[i + 3], sep);
  if (components.size() < 2 || components[1] != "Sub Frame")
    throw Error(where(path, n + 3, "section '" + s.name + "': its Frame line starts '" + excerpt(text[i + 3]) +
                                       "', not 'Frame,Sub Frame'"));
  size_t first_row = i + 4;
  std::vector<std::string> units;
  if (first_row < text.size() && !blank(text[first_row]) && cells_of(text[first_row], sep).front().empty()) {
    units = cells_of(text[first_row], sep);  // ",,deg,deg,...": no frame number
    ++first_row;
  }
  if (units.size() > components.size() || names.size() > components.size())
    throw Error(where(path, units.size() > components.size() ? n + 4 : n + 2,
                      "section '" + s.name + "': more cells than its Frame line (line " + std::to_string(n + 3) + ") has"));
  CsvTable& t = s.table;
  t.path = path;
  t.header_line = n + 3;
  t.header = {"Frame", "Sub Frame"};
  for (size_t c = 2; c < components.size(); ++c) {
    const std::string label = c < names.size() ? names[c] : "";
    if (!label.empty() || s.outputs.empty()) s.outputs.push_back(NexusOutput{label, c, {}, {}});
    NexusOutput& o = s.outputs.back();
    o.components.push_back(components[c]);
    o.units.push_back(c < units.size() ? units[c] : "");
    t.header.push_back(o.label + " " + components[c]);
  }
  size_t k = first_row;
  for (; k < text.size() && !blank(text[k]); ++k) {
    std::vector<std::string> cells = cells_of(text[k], sep);
    const long line = static_cast<long>(k) + 1;
    const bool last = k + 1 == text.size() && !l.last_has_newline;
    if (is_cut_off_last_row(last, cells, t.header.size(), t.rows.empty() ? nullptr : &t.rows.back())) {
      x.warnings.push_back(cut_off_row_warning(path, line));
      continue;
    }
    if (cells.size() > t.header.size())
      throw Error(where(path, line, "section '" + s.name + "': row has " + std::to_string(cells.size()) +
                                        " cells, its Frame line (line " + std::to_string(n + 3) + ") has " +
                                        std::to_string(t.header.size())));
    cells.resize(t.header.size());  // a short row: its last outputs not computed in that frame
    t.rows.push_back(std::move(cells));
    t.line.push_back(line);
  }
  if (t.rows.empty()) throw Error(where(path, n, "section '" + s.name + "' has no rows"));
  x.sections.push_back(std::move(s));
  return k;
}

}  // namespace

int NexusSection::find(std::string_view name) const {
  std::vector<std::string> labels;
  labels.reserve(outputs.size());
  for (const NexusOutput& o : outputs) labels.push_back(o.label);
  return find_model_output(labels, name, table.path, "output");
}

namespace {
// An output's components are distinct (X,Y,Z): one twice means a name sits
// over the wrong column (a separator added or lost on the names line), and
// every output after it would be read from the wrong columns. Checked for the
// whole section before any of its columns is read.
void require_names_line_up(const NexusSection& s) {
  for (const NexusOutput& o : s.outputs)
    for (size_t c = 0; c < o.components.size(); ++c)
      for (size_t d = 0; d < c; ++d)
        if (o.components[c] == o.components[d])
          throw Error(where(s.table.path, s.line + 2,
                            "section '" + s.name + "': " + o.label + " has component " + o.components[c] + " twice (" +
                                names_summary(o.components) + "): its name and the Frame line (line " +
                                std::to_string(s.table.header_line) + ") do not line up"));
}

size_t component_index(const NexusSection& s, size_t index, const std::string& component) {
  require_names_line_up(s);
  const NexusOutput& o = s.outputs.at(index);
  for (size_t c = 0; c < o.components.size(); ++c)
    if (o.components[c] == component) return c;
  throw Error(where(s.table.path, s.table.header_line,
                    "section '" + s.name + "': " + o.label + " has no component " + component + " (it has " +
                        names_summary(o.components) + ")"));
}

}  // namespace

std::string NexusSection::column(size_t index, const std::string& component) const {
  return table.header[outputs.at(index).first_column + component_index(*this, index, component)];
}

std::string NexusSection::unit(size_t index, const std::string& component) const {
  return outputs.at(index).units[component_index(*this, index, component)];
}

std::vector<double> NexusSection::times_s() const {
  std::vector<double> t = table.numbers("Frame");
  require_increasing(table, "Frame", t);
  for (double& v : t) v = (v - 1.0) / rate_hz;
  return t;
}

const NexusSection& NexusExport::section(const std::string& name, const std::string& hint) const {
  std::vector<std::string> names;
  for (const NexusSection& s : sections) {
    if (s.name == name) return s;
    names.push_back(s.name);
  }
  throw Error(path + ": no '" + name + "' section (it has: " + names_summary(names) + "); " + hint);
}

bool is_nexus_export(const std::string& path) {
  const Lines l = read_lines(path, 64);
  size_t i = 0;
  while (i < l.text.size() && blank(l.text[i])) ++i;
  if (i + 3 >= l.text.size()) return false;
  const char sep = separator_of(l.text[i + 3]);
  double rate = 0;
  const std::vector<std::string> name = cells_of(l.text[i], sep), r = cells_of(l.text[i + 1], sep),
                                 frame = cells_of(l.text[i + 3], sep);
  return name.size() == 1 && r.size() == 1 && positive_number(r[0], rate) && frame.size() >= 2 &&
         frame[0] == "Frame" && frame[1] == "Sub Frame";
}

NexusExport read_nexus_export(const std::string& path) {
  const Lines l = read_lines(path);
  NexusExport x;
  x.path = path;
  for (size_t i = 0; i < l.text.size();) {
    if (blank(l.text[i])) {
      ++i;
      continue;
    }
    i = read_section(path, l, i, x);
  }
  if (x.sections.empty()) throw Error(path + ": empty file (no section) " + kLayout);
  return x;
}

}  // namespace bws::datasets
