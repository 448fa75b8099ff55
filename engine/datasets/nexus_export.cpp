#include "datasets/nexus_export.hpp"

#include "core/error.hpp"
#include "core/input_file.hpp"
#include "core/text.hpp"
#include "datasets/model_output_name.hpp"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <algorithm>
#include <fstream>
#include <iterator>

namespace bws::datasets {
namespace {

// The file line by line, without line ends and a first line's UTF-8
// byte-order mark, with one line of lookahead. Streamed: a trial's Devices
// section (force plates and EMG at 1000-2000 Hz) can be hundreds of MB that
// no caller reads.
class LineSource {
 public:
  LineSource(const std::string& path, size_t max_lines = SIZE_MAX) : path_(path), max_lines_(max_lines) {
    require_regular_file(path, path);
    in_.open(path, std::ios::binary);
    if (!in_) throw Error(path + ": cannot open (missing or unreadable)");
  }
  // The next line into `s`; false at the end of the file.
  bool next(std::string& s) {
    if (has_pushed_back_) {
      has_pushed_back_ = false;
      s.swap(pushed_back_);
      ++line_;
      return true;
    }
    if (read_ >= max_lines_ || !std::getline(in_, s)) return false;
    ++read_;
    ++line_;
    if (!s.empty() && s.back() == '\r') s.pop_back();
    if (line_ == 1) {
      if (const std::string why = utf16_refusal(s); !why.empty()) throw Error(where(path_, 1, why));
      drop_utf8_bom(s);
    }
    // getline stops at the end of the file without a newline only on the last line.
    cut_off_ = in_.eof();
    return true;
  }
  // Gives `s`, the line just read, back to the next call of next().
  void put_back(std::string& s) {
    pushed_back_.swap(s);
    has_pushed_back_ = true;
    --line_;
  }
  long line() const { return line_; }  // file line of the last line read
  // The last line read is the file's last and has no newline (also when it
  // was put back and read again: no line was read from the file since).
  bool last_line_cut_off() const { return cut_off_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  size_t max_lines_, read_ = 0;
  long line_ = 0;
  bool cut_off_ = false, has_pushed_back_ = false;
  std::string pushed_back_;
};

// The cells of a line, trimmed, trailing empty ones dropped (Nexus pads
// section names and rates with separators in some exports). Views into line.
void split_cells(std::string_view line, char separator, std::vector<std::string_view>& out) {
  out.clear();
  constexpr std::string_view kBlanks = " \t\r";
  size_t start = 0;
  for (;;) {
    const size_t at = line.find(separator, start);
    std::string_view cell = line.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start);
    const size_t first = cell.find_first_not_of(kBlanks);
    cell = first == std::string_view::npos ? std::string_view() : cell.substr(first, cell.find_last_not_of(kBlanks) - first + 1);
    out.push_back(cell);
    if (at == std::string_view::npos) break;
    start = at + 1;
  }
  while (!out.empty() && out.back().empty()) out.pop_back();
}

std::vector<std::string> cells_of(std::string_view line, char separator) {
  std::vector<std::string_view> views;
  split_cells(line, separator, views);
  return std::vector<std::string>(views.begin(), views.end());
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

// The columns of section s to keep: all of them without a selection;
// with one, for its section, Frame, Sub Frame and the named outputs'
// columns, and for the other sections none (their rows are skipped).
std::vector<bool> columns_kept(const NexusSection& s, size_t columns, const NexusSelection* selection) {
  if (selection == nullptr) return std::vector<bool>(columns, true);
  std::vector<bool> keep(columns, false);
  if (s.name != selection->section) return keep;
  keep[0] = keep[1] = true;
  std::vector<std::string> labels;
  for (const NexusOutput& o : s.outputs) labels.push_back(o.label);
  for (const std::string& name : selection->outputs) {
    const int i = find_model_output(labels, name, s.table.path, "output");  // two subjects: refused here
    if (i < 0) continue;  // the caller says what is missing
    const NexusOutput& o = s.outputs[static_cast<size_t>(i)];
    for (size_t c = 0; c < o.components.size(); ++c) keep[o.first_column + c] = true;
  }
  return keep;
}

// The section whose name is the line just read from `in`; reads up to and
// including the blank line after its last row (or the end of the file).
void read_section(LineSource& in, std::string name_line, NexusExport& x, const NexusSelection* selection) {
  const std::string& path = in.path();
  const long n = in.line();  // file line of the name
  std::string header[3];     // rate, names, Frame line
  for (std::string& h : header)
    if (!in.next(h))
      throw Error(where(path, n, "the file ends before the line 'Frame,Sub Frame,...' of the section named here ('" +
                                     excerpt(trim(name_line)) + "') " + kLayout));
  if (trim(header[2]).compare(0, 5, "Frame") != 0)
    throw Error(where(path, n + 3, "expected the line 'Frame,Sub Frame,...' of the section named on line " +
                                       std::to_string(n) + " ('" + excerpt(trim(name_line)) + "') " + kLayout));
  const char sep = separator_of(header[2]);
  NexusSection s;
  s.line = n;
  const std::vector<std::string> name = cells_of(name_line, sep);
  if (name.size() != 1) throw Error(where(path, n, "a section's name stands alone on its line; got '" + excerpt(name_line) + "' " + kLayout));
  s.name = name[0];
  const std::vector<std::string> rate = cells_of(header[0], sep);
  if (rate.size() != 1 || !positive_number(rate[0], s.rate_hz))
    throw Error(where(path, n + 1, "section '" + s.name + "': its rate '" + excerpt(header[0]) +
                                       "' is not a positive number of Hz"));
  const std::vector<std::string> names = cells_of(header[1], sep);
  const std::vector<std::string> components = cells_of(header[2], sep);
  if (components.size() < 2 || components[1] != "Sub Frame")
    throw Error(where(path, n + 3, "section '" + s.name + "': its Frame line starts '" + excerpt(header[2]) +
                                       "', not 'Frame,Sub Frame'"));
  std::vector<std::string> units;
  std::string line;
  if (in.next(line)) {
    if (!blank(line) && cells_of(line, sep).front().empty()) units = cells_of(line, sep);  // ",,deg,deg,...": no frame number
    else in.put_back(line);
  }
  if (units.size() > components.size() || names.size() > components.size())
    throw Error(where(path, units.size() > components.size() ? n + 4 : n + 2,
                      "section '" + s.name + "': more cells than its Frame line (line " + std::to_string(n + 3) + ") has"));
  CsvTable& t = s.table;
  t.path = path;
  t.header_line = n + 3;
  std::vector<std::string> full_header{"Frame", "Sub Frame"};
  for (size_t c = 2; c < components.size(); ++c) {
    const std::string label = c < names.size() ? names[c] : "";
    if (!label.empty() || s.outputs.empty()) s.outputs.push_back(NexusOutput{label, c, {}, {}});
    NexusOutput& o = s.outputs.back();
    o.components.push_back(components[c]);
    o.units.push_back(c < units.size() ? units[c] : "");
    full_header.push_back(o.label + " " + components[c]);
  }
  // The kept columns make the table; each output's first_column moves to
  // where its columns are in it (npos for an output not kept).
  const std::vector<bool> keep = columns_kept(s, full_header.size(), selection);
  std::vector<size_t> kept;
  for (size_t c = 0; c < keep.size(); ++c)
    if (keep[c]) kept.push_back(c);
  for (NexusOutput& o : s.outputs) {
    const auto at = std::find(kept.begin(), kept.end(), o.first_column);
    o.first_column = at == kept.end() ? NexusOutput::kNotRead : static_cast<size_t>(at - kept.begin());
  }
  for (size_t c : kept) t.header.push_back(full_header[c]);
  s.rows_read = !kept.empty();
  // Rows. Every row's width is checked; only the kept cells are stored.
  std::vector<std::string_view> cells;
  std::string previous;  // the row before, for telling a cut-off last row
  long rows = 0;
  while (in.next(line) && !blank(line)) {
    ++rows;
    if (!s.rows_read) continue;
    split_cells(line, sep, cells);
    if (in.last_line_cut_off()) {
      const std::vector<std::string> now(cells.begin(), cells.end()), before = cells_of(previous, sep);
      if (is_cut_off_last_row(true, now, full_header.size(), rows == 1 ? nullptr : &before)) {
        x.warnings.push_back(cut_off_row_warning(path, in.line()));
        --rows;
        continue;
      }
    }
    if (cells.size() > full_header.size())
      throw Error(where(path, in.line(), "section '" + s.name + "': row has " + std::to_string(cells.size()) +
                                             " cells, its Frame line (line " + std::to_string(n + 3) + ") has " +
                                             std::to_string(full_header.size())));
    std::vector<std::string> row;
    row.reserve(kept.size());
    // A short row: its last outputs not computed in that frame (empty cells).
    for (size_t c : kept) row.emplace_back(c < cells.size() ? cells[c] : std::string_view());
    t.rows.push_back(std::move(row));
    t.line.push_back(in.line());
    previous.swap(line);
  }
  if (rows == 0) throw Error(where(path, n, "section '" + s.name + "' has no rows"));
  x.sections.push_back(std::move(s));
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
  const size_t c = component_index(*this, index, component);
  BWS_DEMAND(outputs.at(index).first_column != NexusOutput::kNotRead);  // read_nexus_export's selection names it
  return table.header[outputs.at(index).first_column + c];
}

std::string NexusSection::unit(size_t index, const std::string& component) const {
  return outputs.at(index).units[component_index(*this, index, component)];
}

std::vector<double> NexusSection::times_s() const {
  BWS_DEMAND(rows_read);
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
  LineSource in(path, 64);
  std::string first;
  while (in.next(first) && blank(first)) {
  }
  std::string rate, names, frame_line;
  if (first.empty() || !in.next(rate) || !in.next(names) || !in.next(frame_line)) return false;
  const char sep = separator_of(frame_line);
  double hz = 0;
  const std::vector<std::string> name = cells_of(first, sep), r = cells_of(rate, sep), frame = cells_of(frame_line, sep);
  return name.size() == 1 && r.size() == 1 && positive_number(r[0], hz) && frame.size() >= 2 && frame[0] == "Frame" &&
         frame[1] == "Sub Frame";
}

NexusExport read_nexus_export(const std::string& path, const NexusSelection* selection) {
  LineSource in(path);
  NexusExport x;
  x.path = path;
  std::string line;
  while (in.next(line))
    if (!blank(line)) read_section(in, line, x, selection);
  if (x.sections.empty()) throw Error(path + ": empty file (no section) " + kLayout);
  return x;
}

}  // namespace bws::datasets
