#include "kinematics/readers.hpp"

#include "core/error.hpp"
#include "core/input_file.hpp"
#include "core/rotation.hpp"
#include "core/text.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

namespace bws::kinematics {
namespace {

struct Row {
  long line;
  std::vector<std::string> cells;
};

struct Table {
  std::string path;
  std::vector<std::string> header;
  long header_line = 0;
  std::vector<Row> rows;
  std::vector<std::string> comments;  // the comment lines before the header, prefix removed
  std::vector<long> comment_lines;    // ... and their line numbers
  std::vector<std::string> warnings;  // a cut-off last row that was left out
};

std::vector<std::string> split(const std::string& s, char delim) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(s);
  while (std::getline(ss, cell, delim)) out.push_back(cell);
  if (!s.empty() && s.back() == delim) out.emplace_back();
  return out;
}

void strip_cr(std::string& s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) s.pop_back();
}

// The header line's separator: a tab, else a semicolon in a line without
// commas (European exports, whose numbers then have decimal commas), else a
// comma.
char detect_delimiter(const std::string& header) {
  if (header.find('\t') != std::string::npos) return '\t';
  if (header.find(';') != std::string::npos && header.find(',') == std::string::npos) return ';';
  return ',';
}

// Reads a delimited table. Lines before the header are skipped while they
// start with comment_prefix, or (for .sto) up to and including `end_marker`.
// delim 0: detected from the header line. With is_header, a line before the
// header that it refuses (given the line's cells) is kept as a comment too:
// a preamble without a comment prefix, as Xsens DOT writes ("sep=,",
// "DeviceTag:,bei", ...).
using HeaderTest = bool (*)(const std::vector<std::string>& cells);
Table read_table(const std::string& path, char delim, const std::string& comment_prefix,
                 const std::string& end_marker, HeaderTest is_header = nullptr) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error(path + ": is a folder, not a recording (per-sensor files: bws kinematics --pelvis F --thigh-r F "
                       "--shank-r F --thigh-l F --shank-l F)");
  require_regular_file(path, path);
  std::ifstream in(path);
  if (!in) throw Error(where(path, 0, "cannot open file"));
  Table t;
  t.path = path;
  std::string s;
  long line = 0;
  bool in_header = !end_marker.empty();
  bool saw_anything = false;
  while (std::getline(in, s)) {
    ++line;
    strip_cr(s);
    if (line == 1) {
      if (const std::string why = utf16_refusal(s); !why.empty()) throw Error(where(path, 1, why));
      drop_utf8_bom(s);
    }
    saw_anything = saw_anything || !s.empty();
    if (in_header) {
      if (s == end_marker) in_header = false;
      continue;
    }
    if (!comment_prefix.empty() && s.compare(0, comment_prefix.size(), comment_prefix) == 0) {
      if (t.header.empty()) {
        t.comments.push_back(s.substr(comment_prefix.size()));
        t.comment_lines.push_back(line);
      }
      continue;
    }
    if (s.empty()) continue;
    if (t.header.empty()) {
      const char d = delim != 0 ? delim : detect_delimiter(s);
      std::vector<std::string> cells = split(s, d);
      if (is_header != nullptr && !is_header(cells)) {
        t.comments.push_back(s);
        t.comment_lines.push_back(line);
        continue;
      }
      delim = d;
      t.header = std::move(cells);
      t.header_line = line;
      continue;
    }
    std::vector<std::string> cells = split(s, delim);
    // Semicolons separate cells where the comma is the decimal mark
    // (an export or a spreadsheet with German, French, ... settings).
    if (delim == ';')
      for (std::string& c : cells) std::replace(c.begin(), c.end(), ',', '.');
    // A file cut off inside its last row keeps the rows before it
    // (core/input_file.hpp); a short row elsewhere stays an error.
    if (is_cut_off_last_row(in.eof(), cells, t.header.size(), t.rows.empty() ? nullptr : &t.rows.back().cells)) {
      t.warnings.push_back(cut_off_row_warning(path, line));
      continue;
    }
    t.rows.push_back({line, std::move(cells)});
  }
  if (!saw_anything) throw Error(where(path, 0, "file is empty"));
  if (in_header) throw Error(where(path, line, "header has no '" + end_marker + "' line (truncated file?)"));
  // With is_header the caller says what its header lacks.
  if (t.header.empty() && is_header == nullptr) throw Error(where(path, line, "no column header line"));
  return t;
}

int find_column(const Table& t, const std::string& name) {
  for (size_t i = 0; i < t.header.size(); ++i)
    if (t.header[i] == name) return static_cast<int>(i);
  return -1;
}

int column(const Table& t, const std::string& name) {
  const int c = find_column(t, name);
  if (c < 0) throw Error(where(t.path, t.header_line, "missing column '" + name + "'"));
  return c;
}

// The sensors a table's header holds, given each sensor's first column name
// (worn_sensors refuses a set no joint angle can come from).
SensorSet worn_in_header(const Table& t, const std::array<std::string, kNumSegments>& first_columns) {
  SensorSet has{};
  std::array<std::string, kNumSegments> quoted;
  for (Segment s : kSegments) {
    has[index(s)] = find_column(t, first_columns[index(s)]) >= 0;
    quoted[index(s)] = "column '" + first_columns[index(s)] + "'";
  }
  return worn_sensors(has, quoted, t.path, t.header_line);
}

double number(const std::string& cell, const std::string& path, long line, const std::string& what) {
  const char* b = cell.c_str();
  char* e = nullptr;
  errno = 0;
  const double v = std::strtod(b, &e);
  while (e && (*e == ' ' || *e == '\t')) ++e;
  if (cell.empty() || e == b || *e != '\0' || errno == ERANGE)
    throw Error(where(path, line, what + ": '" + excerpt(cell) + "' is not a number"));
  return v;
}

void require_cells(const Table& t, const Row& r) {
  if (r.cells.size() < t.header.size()) {
    throw Error(where(t.path, r.line, "truncated row: expected " + std::to_string(t.header.size()) +
                                          " columns, got " + std::to_string(r.cells.size())));
  }
}

void finish(ImuRecording& rec, FramesNeeded needed) { check_timing(rec, needed); }

}  // namespace

ImuRecording read_sto(const std::string& path, FramesNeeded needed) {
  const Table t = read_table(path, '\t', "", "endheader");
  const int tc = column(t, "time");
  const std::array<std::string, kNumSegments> names{"pelvis_imu", "femur_r_imu", "tibia_r_imu", "femur_l_imu",
                                                     "tibia_l_imu"};
  ImuRecording rec;
  rec.worn = worn_in_header(t, names);
  const std::vector<Segment> worn = worn_segments(rec.worn);
  std::array<int, kNumSegments> col{};
  for (Segment s : worn) col[index(s)] = column(t, names[index(s)]);
  rec.source = path;
  rec.warnings = t.warnings;
  for (const Row& r : t.rows) {
    require_cells(t, r);
    ImuFrame f;
    f.t_s = number(r.cells[tc], path, r.line, "time");
    for (Segment s : worn) {
      const std::string& cell = r.cells[col[index(s)]];
      const std::vector<std::string> parts = split(cell, ',');
      if (parts.size() != 4)
        throw Error(where(path, r.line, names[index(s)] + ": '" + cell +
                                            "' is not a quaternion w,x,y,z"));
      double v[4];
      for (int k = 0; k < 4; ++k) v[k] = number(parts[k], path, r.line, names[index(s)]);
      f.q_ws[index(s)] = quat_wxyz(v[0], v[1], v[2], v[3]);
      f.valid[index(s)] = accept_quaternion(f.q_ws[index(s)], path, r.line, s, rec.warnings);
    }
    rec.frames.push_back(f);
    rec.line.push_back(r.line);
  }
  finish(rec, needed);
  return rec;
}

namespace {
const char* kComp[4] = {"qw", "qx", "qy", "qz"};
}

ImuRecording read_imu_csv(const std::string& path, FramesNeeded needed) {
  const Table t = read_table(path, ',', "#", "");
  const int tc = column(t, "time_s");
  std::array<std::string, kNumSegments> first_columns;
  for (Segment s : kSegments) first_columns[index(s)] = std::string(segment_name(s)) + "_" + kComp[0];
  ImuRecording rec;
  rec.worn = worn_in_header(t, first_columns);
  const std::vector<Segment> worn = worn_segments(rec.worn);
  std::array<std::array<int, 4>, kNumSegments> col{};
  for (Segment s : worn)
    for (int k = 0; k < 4; ++k) col[index(s)][k] = column(t, std::string(segment_name(s)) + "_" + kComp[k]);
  rec.source = path;
  rec.warnings = t.warnings;
  for (const Row& r : t.rows) {
    require_cells(t, r);
    ImuFrame f;
    f.t_s = number(r.cells[tc], path, r.line, "time_s");
    for (Segment s : worn) {
      double v[4];
      for (int k = 0; k < 4; ++k) v[k] = number(r.cells[col[index(s)][k]], path, r.line, t.header[col[index(s)][k]]);
      f.q_ws[index(s)] = quat_wxyz(v[0], v[1], v[2], v[3]);
      f.valid[index(s)] = accept_quaternion(f.q_ws[index(s)], path, r.line, s, rec.warnings);
    }
    rec.frames.push_back(f);
    rec.line.push_back(r.line);
  }
  finish(rec, needed);
  return rec;
}

void write_imu_csv(const std::string& path, const ImuRecording& rec) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error(where(path, 0, "cannot open for writing"));
  // Only the sensors worn: an unworn one's columns would read back as a
  // sensor whose every sample is flagged.
  const std::vector<Segment> worn = worn_segments(rec.worn);
  std::fputs("time_s", f);
  for (Segment s : worn)
    for (int k = 0; k < 4; ++k) std::fprintf(f, ",%s_%s", segment_name(s), kComp[k]);
  std::fputc('\n', f);
  for (const ImuFrame& fr : rec.frames) {
    std::fprintf(f, "%.17g", fr.t_s);
    for (Segment s : worn) {
      const Eigen::Quaterniond& q = fr.q_ws[index(s)];
      // An invalid sample is written as NaN so that reading it back flags it
      // again instead of turning it into a plausible orientation.
      if (fr.valid[index(s)])
        std::fprintf(f, ",%.17g,%.17g,%.17g,%.17g", q.w(), q.x(), q.y(), q.z());
      else
        std::fputs(",nan,nan,nan,nan", f);
    }
    std::fputc('\n', f);
  }
  if (std::fclose(f) != 0) throw Error(where(path, 0, "write failed"));
}

ImuRecording read_imu_file(const std::string& path, FramesNeeded needed) {
  if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".sto") == 0) return read_sto(path, needed);
  return read_imu_csv(path, needed);
}

namespace {

// How a per-sensor file gives the orientation: an export holds one of these,
// in whichever the recording software was set to (Xsens MT Manager offers all
// three; OpenSim's own Xsens reader takes only the matrix).
enum class OrientationForm { Quaternion, Matrix, Euler };

// One per-sensor file as read_sensor_files takes it.
struct SensorTable {
  Table table;
  OrientationForm form = OrientationForm::Quaternion;
  // Quaternion: w, x, y, z. Matrix: R11, R12, R13, R21, ... R33 (row by row).
  // Euler: roll, pitch, yaw [deg]. The first 4, 9 or 3 are used.
  std::array<int, 9> orientation_cols{};
  // The file's world frame to the bws world (z up), for NWU and NED files
  // (Xsens "Coordinate system"); none for ENU and files that do not say.
  std::optional<Eigen::Quaterniond> world_to_bws;
  int time_col = -1;     // time_s
  int counter_col = -1;  // PacketCounter
  double rate_hz = 0;    // from the file's comments; 0 = none given
};

// The quaternion columns of an export, scalar first.
constexpr std::array<std::array<const char*, 4>, 4> kQuaternionColumns{{
    {"Quat_q0", "Quat_q1", "Quat_q2", "Quat_q3"},  // Xsens MT Manager
    {"Quat_W", "Quat_X", "Quat_Y", "Quat_Z"},      // Xsens DOT
    {"ori_1", "ori_2", "ori_3", "ori_4"},          // gaittoolbox
    {"qw", "qx", "qy", "qz"},
}};
// The rotation matrix R_GS by entry, row by row (MT Manager writes them down
// each column: Mat[1][1], Mat[2][1], ...; they are found by name).
constexpr std::array<const char*, 9> kMatrixColumns{"Mat[1][1]", "Mat[1][2]", "Mat[1][3]",
                                                    "Mat[2][1]", "Mat[2][2]", "Mat[2][3]",
                                                    "Mat[3][1]", "Mat[3][2]", "Mat[3][3]"};
// Xsens Euler angles in degrees: roll about x, pitch about y, yaw about z,
// R_GS = Rz(yaw) * Ry(pitch) * Rx(roll) (the MTi/MTw and DOT manuals).
constexpr std::array<std::array<const char*, 3>, 2> kEulerColumns{{
    {"Roll", "Pitch", "Yaw"},           // Xsens MT Manager
    {"Euler_X", "Euler_Y", "Euler_Z"},  // Xsens DOT
}};
// An orientation matrix is taken as orthonormal when no entry of R^T R - I
// is further from 0 than this: exports print 6 decimals (~1e-6), and a
// matrix this far off is not a rotation that was rounded.
constexpr double kOrthonormalTolerance = 1e-3;
// An Euler angle beyond a full turn is not one an exporter writes.
constexpr double kMaxEulerDeg = 360.0;

// Xsens MT Manager's "Coordinate system: ENU" comment (ENU, NED or NWU; files
// without it are taken as z up, as the Xsens default and the gaittoolbox
// are). The bws world is z up; its heading does not matter (calibration and
// joint angles use relative rotations and the vertical), so ENU and NWU only
// turn about z while NED turns the vertical over.
std::optional<Eigen::Quaterniond> world_frame_turn(const Table& t) {
  for (size_t i = 0; i < t.comments.size(); ++i) {
    const std::string& c = t.comments[i];
    const size_t at = c.find("Coordinate system:");
    if (at == std::string::npos) continue;
    std::string v = c.substr(at + std::strlen("Coordinate system:"));
    v.erase(0, v.find_first_not_of(" \t"));
    v.erase(v.find_last_not_of(" \t") + 1);
    Eigen::Matrix3d R;  // columns: the file's x, y, z axes in ENU
    if (v == "ENU") return std::nullopt;
    if (v == "NWU") R << 0, -1, 0, 1, 0, 0, 0, 0, 1;        // north, west, up
    else if (v == "NED") R << 0, 1, 0, 1, 0, 0, 0, 0, -1;   // north, east, down
    else
      throw Error(where(t.path, t.comment_lines[i],
                        "coordinate system '" + v + "' is not one of ENU, NED, NWU"));
    return Eigen::Quaterniond(R);
  }
  return std::nullopt;
}

// "Update Rate: 100.0Hz" (Xsens MT Manager), "OutputRate:,60Hz" (Xsens DOT's
// preamble) or "fs=100" (gaittoolbox) in a comment line.
double rate_from_comments(const std::vector<std::string>& comments) {
  for (const std::string& c : comments)
    for (const char* key : {"Update Rate:", "OutputRate:", "fs="}) {
      const size_t at = c.find(key);
      if (at == std::string::npos) continue;
      const char* b = c.c_str() + at + std::strlen(key);
      while (*b == ',' || *b == ';' || *b == '\t') ++b;  // a preamble line's cell separator
      char* e = nullptr;
      const double v = std::strtod(b, &e);
      if (e != b && std::isfinite(v) && v > 0) return v;
    }
  return 0;
}

// A per-sensor file's header: the first line with a time, counter or
// orientation column. What comes before it is the exporter's preamble.
bool is_sensor_header(const std::vector<std::string>& cells) {
  for (const std::string& c : cells) {
    if (c == "time_s" || c == "PacketCounter") return true;
    for (const auto& names : kQuaternionColumns)
      if (std::find(names.begin(), names.end(), c) != names.end()) return true;
    for (const auto& names : kEulerColumns)
      if (std::find(names.begin(), names.end(), c) != names.end()) return true;
    if (std::find(kMatrixColumns.begin(), kMatrixColumns.end(), c) != kMatrixColumns.end()) return true;
  }
  return false;
}

SensorTable read_sensor_table(const std::string& path, Segment segment) {
  SensorTable st;
  st.table = read_table(path, 0, "//", "", is_sensor_header);
  if (st.table.header.empty())
    throw Error(where(path, 0, std::string("sensor ") + segment_name(segment) +
                                   ": no header line with a time, PacketCounter or orientation column"));
  const Table& t = st.table;
  // The first complete set of columns, the most exact form first.
  auto take = [&](OrientationForm form, const auto& names) {
    std::array<int, 9> c{};
    for (size_t k = 0; k < names.size(); ++k)
      if ((c[k] = find_column(t, names[k])) < 0) return false;
    st.form = form;
    st.orientation_cols = c;
    return true;
  };
  bool found = false;
  for (const auto& names : kQuaternionColumns) found = found || take(OrientationForm::Quaternion, names);
  found = found || take(OrientationForm::Matrix, kMatrixColumns);
  for (const auto& names : kEulerColumns) found = found || take(OrientationForm::Euler, names);
  if (!found)
    throw Error(where(path, t.header_line, std::string("sensor ") + segment_name(segment) +
                                               ": no orientation columns (a quaternion: Quat_q0..Quat_q3, "
                                               "Quat_W..Quat_Z, ori_1..ori_4 or qw,qx,qy,qz; a rotation matrix: "
                                               "Mat[1][1]..Mat[3][3]; Euler angles: Roll,Pitch,Yaw or "
                                               "Euler_X..Euler_Z)"));
  st.world_to_bws = world_frame_turn(t);
  if (t.rows.empty()) throw Error(where(path, t.header_line, "no data rows"));
  st.time_col = find_column(t, "time_s");
  st.counter_col = find_column(t, "PacketCounter");
  st.rate_hz = rate_from_comments(t.comments);
  return st;
}

// A 16-bit Xsens packet counter, unwrapped: each row's counter relative to
// the file's first, plus 65536 per wrap. A counter that repeats or goes back
// by less than half the range is a duplicated or late packet (-1).
struct Counters {
  long first_raw = 0;     // the first row's counter as written
  std::vector<long> rel;  // per row: packets since the first, or -1
};
Counters unwrap_counters(const SensorTable& st, std::vector<std::string>& warnings) {
  const Table& t = st.table;
  Counters out;
  out.rel.assign(t.rows.size(), -1);
  auto raw_of = [&](size_t i) {
    const Row& r = t.rows[i];
    require_cells(t, r);
    const double c = number(r.cells[st.counter_col], t.path, r.line, "PacketCounter");
    if (!(c >= 0 && c < 65536 && c == std::floor(c)))
      throw Error(where(t.path, r.line, "PacketCounter: '" + excerpt(r.cells[st.counter_col]) + "' is not a 16-bit counter"));
    return static_cast<long>(c);
  };
  // The counter relative to the first, given the previous accepted row's raw
  // counter and the wraps so far (a drop of more than half the range is a wrap).
  auto relative = [&](long raw, long previous_raw, long& wraps) {
    if (previous_raw >= 0 && raw < previous_raw && previous_raw - raw > 32768) wraps += 65536;
    return raw - out.first_raw + wraps;
  };
  long previous_raw = -1, wraps = 0, last = -1;
  size_t start = 0;
  // The first row's counter is the origin; if it is the damaged one (the
  // next two rows run on from each other but not from it), start at the next.
  if (t.rows.size() >= 3) {
    const auto ahead = [](long from, long to) { return ((to - from) % 65536 + 65536) % 65536; };
    const long r0 = raw_of(0), r1 = raw_of(1), r2 = raw_of(2);
    if (ahead(r0, r1) > 32768 && ahead(r1, r2) > 0 && ahead(r1, r2) < 32768) {
      warnings.push_back(where(t.path, t.rows[0].line, "PacketCounter " + t.rows[0].cells[st.counter_col] +
                                                           " jumps ahead of the rows after it; row skipped"));
      start = 1;
    }
  }
  for (size_t i = start; i < t.rows.size(); ++i) {
    const Row& r = t.rows[i];
    const long raw = raw_of(i);
    if (previous_raw < 0) out.first_raw = raw;
    long w = wraps;
    const long rel = relative(raw, previous_raw, w);
    if (rel <= last) {
      warnings.push_back(where(t.path, r.line, "PacketCounter " + r.cells[st.counter_col] +
                                                   " repeats or goes back; row skipped"));
      continue;
    }
    // A counter that jumps ahead while the next row's comes in between is
    // the damaged one (a changed digit): taking it would make every row
    // after it "go back" and be skipped. A real gap is followed by counters
    // after it.
    if (rel > last + 1 && last >= 0 && i + 1 < t.rows.size()) {
      long w_next = wraps;
      const long next = relative(raw_of(i + 1), previous_raw, w_next);
      if (next > last && next < rel) {
        warnings.push_back(where(t.path, r.line, "PacketCounter " + r.cells[st.counter_col] +
                                                     " jumps ahead of the rows around it; row skipped"));
        continue;
      }
    }
    wraps = w;
    previous_raw = raw;
    out.rel[i] = last = rel;
  }
  return out;
}

// One row's sensor-to-world orientation in the bws world, and whether the
// sample is usable; an unusable one is flagged with a warning naming the
// file, line and sensor, as a bad quaternion is.
bool row_orientation(const SensorTable& st, const Row& r, Segment s, Eigen::Quaterniond& q,
                     std::vector<std::string>& warnings) {
  const Table& t = st.table;
  auto cell = [&](int k) {
    const int c = st.orientation_cols[static_cast<size_t>(k)];
    return number(r.cells[static_cast<size_t>(c)], t.path, r.line, t.header[static_cast<size_t>(c)]);
  };
  auto flag = [&](const std::string& why) {
    warnings.push_back(where(t.path, r.line, std::string("sensor ") + segment_name(s) + ": " + why + "; sample flagged"));
    q = Eigen::Quaterniond::Identity();
    return false;
  };
  switch (st.form) {
    case OrientationForm::Quaternion:
      q = quat_wxyz(cell(0), cell(1), cell(2), cell(3));
      if (!accept_quaternion(q, t.path, r.line, s, warnings)) return false;
      break;
    case OrientationForm::Matrix: {
      Eigen::Matrix3d R;
      for (int k = 0; k < 9; ++k) R(k / 3, k % 3) = cell(k);
      if (!R.allFinite()) return flag("rotation matrix is not a number");
      const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
      if (off > kOrthonormalTolerance || R.determinant() < 0) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "max |R^T R - I| %.3g, det %.3g", off, R.determinant());
        return flag(std::string("rotation matrix is not a rotation (") + buf + ")");
      }
      q = Eigen::Quaterniond(R).normalized();
      break;
    }
    case OrientationForm::Euler: {
      const double roll = cell(0), pitch = cell(1), yaw = cell(2);
      if (!std::isfinite(roll) || !std::isfinite(pitch) || !std::isfinite(yaw))
        return flag("Euler angles are not numbers");
      if (std::abs(roll) > kMaxEulerDeg || std::abs(pitch) > kMaxEulerDeg || std::abs(yaw) > kMaxEulerDeg)
        return flag("Euler angles are not angles in degrees (beyond +-360)");
      q = Eigen::Quaterniond(rotation_from_euler_zyx({rad(roll), rad(pitch), rad(yaw)})).normalized();
      break;
    }
  }
  if (st.world_to_bws) q = *st.world_to_bws * q;
  return true;
}

}  // namespace

ImuRecording read_sensor_files(const std::array<std::string, kNumSegments>& files, double rate_hz,
                               FramesNeeded needed) {
  // A one-leg recording leaves the other leg's two files out ("").
  SensorSet has{};
  std::array<std::string, kNumSegments> names;
  for (Segment s : kSegments) {
    has[index(s)] = !files[index(s)].empty();
    names[index(s)] = std::string("the ") + segment_name(s) + " sensor's file";
  }
  const auto named = std::find_if(files.begin(), files.end(), [](const std::string& f) { return !f.empty(); });
  const SensorSet worn_set = worn_sensors(has, names, named != files.end() ? *named : "sensor files", 0);
  const std::vector<Segment> worn = worn_segments(worn_set);
  std::array<SensorTable, kNumSegments> st;
  for (Segment s : worn) st[index(s)] = read_sensor_table(files[index(s)], s);
  const SensorTable& pelvis = st[index(Segment::Pelvis)];
  // One way of telling time for all the files.
  const bool by_time = pelvis.time_col >= 0, by_counter = !by_time && pelvis.counter_col >= 0;
  for (Segment s : worn) {
    const SensorTable& o = st[index(s)];
    if ((o.time_col >= 0) != by_time || (!by_time && (o.counter_col >= 0) != by_counter))
      throw Error(files[index(s)] + ": tells time differently from " + files[0] +
                  " (time_s, PacketCounter or neither): give files of one kind");
  }
  if (!by_time && rate_hz <= 0) {
    auto hz = [](double v) {
      char b[32];
      std::snprintf(b, sizeof b, "%g Hz", v);
      return std::string(b);
    };
    for (Segment s : worn)
      if (st[index(s)].rate_hz <= 0)
        throw Error(files[index(s)] + ": sampling rate not given (an Xsens 'Update Rate:' or 'OutputRate:' line, or 'fs='); "
                                      "give --rate HZ");
    rate_hz = pelvis.rate_hz;
    for (Segment s : worn)
      if (st[index(s)].rate_hz != rate_hz)
        throw Error(files[index(s)] + ": sampling rate " + hz(st[index(s)].rate_hz) + ", " + files[0] + " says " +
                    hz(rate_hz) + "; give --rate HZ");
  }
  ImuRecording rec;
  rec.worn = worn_set;
  rec.source = files[0];
  for (Segment s : worn) rec.warnings.insert(rec.warnings.end(), st[index(s)].table.warnings.begin(),
                                                 st[index(s)].table.warnings.end());
  // Where each output frame's sample of each sensor is: a row index, or -1.
  std::vector<std::array<long, kNumSegments>> rows;
  if (by_counter) {
    // Sensors of one Xsens recording share the counter; files may start at
    // different packets. Each file's first counter relative to the pelvis
    // file's (mod 2^16) places it; frames run over the packets all the files cover.
    std::array<Counters, kNumSegments> counters;
    for (Segment s : worn) counters[index(s)] = unwrap_counters(st[index(s)], rec.warnings);
    const long pelvis_first = counters[index(Segment::Pelvis)].first_raw;
    std::array<long, kNumSegments> shift{};
    long from = LONG_MIN, to = LONG_MAX;
    for (Segment s : worn) {
      const Counters& c = counters[index(s)];
      shift[index(s)] = ((c.first_raw - pelvis_first) % 65536 + 65536 + 32768) % 65536 - 32768;
      const long last = *std::max_element(c.rel.begin(), c.rel.end());
      from = std::max(from, shift[index(s)]);
      to = std::min(to, shift[index(s)] + last);
    }
    if (to < from) throw Error(files[0] + ": the sensors' files share no packet (PacketCounter ranges do not overlap)");
    // Frames cover the packets all the files share: a file that starts late
    // or ends early (cut short) limits them. Say which, when it costs more
    // than a second.
    // (Kept in span_limits, which an error about the time range quotes.)
    long earliest = LONG_MAX, latest = LONG_MIN;
    for (Segment s : worn) {
      const Counters& c = counters[index(s)];
      earliest = std::min(earliest, shift[index(s)]);
      latest = std::max(latest, shift[index(s)] + *std::max_element(c.rel.begin(), c.rel.end()));
    }
    for (Segment s : worn) {
      const Counters& c = counters[index(s)];
      const long first = shift[index(s)], end = first + *std::max_element(c.rel.begin(), c.rel.end());
      char buf[200];
      if (end == to && latest - to > rate_hz) {
        std::snprintf(buf, sizeof buf, ": its samples end %.2f s before the other files'; the frames end with it", (latest - to) / rate_hz);
        rec.span_limits.push_back(files[index(s)] + buf);
      }
      if (first == from && from - earliest > rate_hz) {
        std::snprintf(buf, sizeof buf, ": its samples start %.2f s after the other files'; the frames start with it", (from - earliest) / rate_hz);
        rec.span_limits.push_back(files[index(s)] + buf);
      }
    }
    rows.assign(static_cast<size_t>(to - from + 1), {-1, -1, -1, -1, -1});
    for (Segment s : worn) {
      const std::vector<long>& rel = counters[index(s)].rel;
      for (size_t i = 0; i < rel.size(); ++i) {
        const long at = rel[i] + shift[index(s)] - from;
        if (rel[i] >= 0 && at >= 0 && at < static_cast<long>(rows.size())) rows[static_cast<size_t>(at)][index(s)] = static_cast<long>(i);
      }
    }
    for (size_t i = 0; i < rows.size(); ++i) {
      ImuFrame f;
      f.t_s = static_cast<double>(i) / rate_hz;
      rec.frames.push_back(f);
    }
  } else {
    // Row for row: the files must have as many rows (and, with time_s, the same times).
    const size_t n = pelvis.table.rows.size();
    for (Segment s : worn)
      if (st[index(s)].table.rows.size() != n)
        throw Error(where(files[index(s)], 0, "has " + std::to_string(st[index(s)].table.rows.size()) + " rows, " +
                                                  files[0] + " has " + std::to_string(n)));
    rows.resize(n);
    for (size_t i = 0; i < n; ++i) {
      ImuFrame f;
      for (Segment s : worn) rows[i][index(s)] = static_cast<long>(i);
      if (by_time) {
        const Row& r = pelvis.table.rows[i];
        require_cells(pelvis.table, r);
        f.t_s = number(r.cells[pelvis.time_col], pelvis.table.path, r.line, "time_s");
        for (Segment s : worn) {
          const Table& t = st[index(s)].table;
          require_cells(t, t.rows[i]);
          const double ts = number(t.rows[i].cells[st[index(s)].time_col], t.path, t.rows[i].line, "time_s");
          if (!(std::abs(ts - f.t_s) <= 1e-6))
            throw Error(where(t.path, t.rows[i].line, "time_s " + t.rows[i].cells[st[index(s)].time_col] +
                                                          " is not the pelvis file's " + r.cells[pelvis.time_col] +
                                                          " of the same row"));
        }
      } else {
        f.t_s = static_cast<double>(i) / rate_hz;
      }
      rec.frames.push_back(f);
    }
  }
  long missing = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    ImuFrame& f = rec.frames[i];
    long line = 0;
    for (Segment s : worn) {
      const long at = rows[i][index(s)];
      if (at < 0) {
        f.valid[index(s)] = false;
        ++missing;
        continue;
      }
      const Table& t = st[index(s)].table;
      const Row& r = t.rows[static_cast<size_t>(at)];
      require_cells(t, r);
      if (s == Segment::Pelvis || line == 0) line = r.line;
      f.valid[index(s)] = row_orientation(st[index(s)], r, s, f.q_ws[index(s)], rec.warnings);
    }
    rec.line.push_back(line);
  }
  if (missing > 0)
    rec.warnings.push_back(files[0] + " and the other sensors' files: " + std::to_string(missing) +
                           " sensor sample(s) missing from their file (PacketCounter gaps); flagged");
  finish(rec, needed);
  return rec;
}

namespace {

// The files in folder whose names start with prefix and end with suffix, sorted.
std::vector<std::string> files_named(const std::string& folder, const std::string& prefix, const std::string& suffix) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() >= prefix.size() + suffix.size() && n.compare(0, prefix.size(), prefix) == 0 &&
        n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

using GyroRows = std::vector<std::array<double, 3>>;

// Gyroscope rows of a clip file (gyr_1..3) or a raw export (Gyr_X..Z).
GyroRows gyro_rows(const std::string& path) {
  const Table t = read_table(path, 0, "//", "");
  const bool clip = std::find(t.header.begin(), t.header.end(), "gyr_1") != t.header.end();
  const std::array<const char*, 3> names = clip ? std::array<const char*, 3>{"gyr_1", "gyr_2", "gyr_3"}
                                                : std::array<const char*, 3>{"Gyr_X", "Gyr_Y", "Gyr_Z"};
  std::array<int, 3> col{};
  for (int k = 0; k < 3; ++k) col[k] = column(t, names[k]);
  GyroRows out;
  out.reserve(t.rows.size());
  for (const Row& r : t.rows) {
    require_cells(t, r);
    std::array<double, 3> g{};
    for (int k = 0; k < 3; ++k) g[k] = number(r.cells[col[k]], path, r.line, names[k]);
    out.push_back(g);
  }
  return out;
}

// Rows of raw at which the first rows of clip appear, digit for digit (both
// files print 6 decimals; 1e-5 allows another rounding of the same value).
std::vector<long> offsets_of(const GyroRows& clip, const GyroRows& raw) {
  const size_t m = std::min<size_t>(clip.size(), 30);
  std::vector<long> out;
  if (m == 0 || raw.size() < clip.size()) return out;
  for (size_t o = 0; o + clip.size() <= raw.size(); ++o) {
    bool same = true;
    for (size_t i = 0; i < m && same; ++i)
      for (int k = 0; k < 3; ++k) same = same && std::fabs(raw[o + i][k] - clip[i][k]) <= 1e-5;
    if (same) out.push_back(static_cast<long>(o));
  }
  return out;
}

}  // namespace

std::vector<std::string> gaittoolbox_trial_names(const std::string& dir) {
  // The trials: vicon/<T>.csv, else imu/<T>-Pelvis.csv.
  std::vector<std::string> names;
  for (const std::string& f : files_named(dir + "/vicon", "", ".csv"))
    names.push_back(std::filesystem::path(f).stem().string());
  if (names.empty())
    for (const std::string& f : files_named(dir + "/imu", "", "-Pelvis.csv")) {
      const std::string n = std::filesystem::path(f).filename().string();
      names.push_back(n.substr(0, n.size() - std::string("-Pelvis.csv").size()));
    }
  return names;
}

GaittoolboxTrial find_gaittoolbox_trial(const std::string& dir, const std::string& name) {
  GaittoolboxTrial t;
  t.dir = dir;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw Error(dir + ": not a folder (a gaittoolbox trial folder holds vicon/, imu/, rawimu/)");
  const std::vector<std::string> names = gaittoolbox_trial_names(dir);
  auto listed = [&] {
    std::string l;
    for (const std::string& n : names) l += (l.empty() ? "" : ", ") + n;
    return l;
  };
  if (!name.empty()) {
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw Error(dir + ": no gaittoolbox trial '" + excerpt(name) + "' (trials: " + (names.empty() ? "none" : listed()) + ")");
    t.name = name;
  } else if (names.size() == 1) {
    t.name = names[0];
  } else {
    throw Error(dir + (names.empty() ? ": no gaittoolbox trial (no vicon/*.csv, no imu/*-Pelvis.csv)"
                                     : ": holds several gaittoolbox trials (" + listed() + "); name one with --trial"));
  }
  const std::string vicon = dir + "/vicon/" + t.name + ".csv";
  if (std::filesystem::exists(vicon, ec)) t.vicon = vicon;
  for (int k = 0; k < kGaittoolboxSensors; ++k) {
    const std::string clip = dir + "/imu/" + t.name + "-" + kGaittoolboxSensorNames[k] + ".csv";
    if (std::filesystem::exists(clip, ec)) t.clip[k] = clip;
  }
  // Which raw file is which sensor's, and where the clip starts in them.
  const std::vector<std::string> raw_files = files_named(dir + "/rawimu", t.name + "-", ".txt");
  if (raw_files.empty()) return t;
  std::vector<GyroRows> raw;
  for (const std::string& f : raw_files) raw.push_back(gyro_rows(f));
  for (int k = 0; k < kGaittoolboxSensors; ++k) {
    if (t.clip[k].empty()) continue;
    const GyroRows clip = gyro_rows(t.clip[k]);
    if (k == 0) t.clip_rows = static_cast<long>(clip.size());
    for (size_t j = 0; j < raw.size(); ++j) {
      const std::vector<long> at = offsets_of(clip, raw[j]);
      if (at.empty()) continue;
      if (at.size() > 1 || !t.raw[k].empty())
        throw Error(t.clip[k] + ": its gyroscope rows appear in more than one place of rawimu/ (" + raw_files[j] +
                    "); which raw file is this sensor's cannot be told");
      if (t.clip_first_raw_row >= 0 && at[0] != t.clip_first_raw_row)
        throw Error(t.clip[k] + ": starts at raw row " + std::to_string(at[0]) + " of " + raw_files[j] +
                    ", the other sensors' clips at row " + std::to_string(t.clip_first_raw_row));
      t.raw[k] = raw_files[j];
      t.clip_first_raw_row = at[0];
    }
  }
  return t;
}

namespace {
// The five files of one shank choice, in Segment order. A leg of which the
// trial holds neither sensor, clip nor raw, was not worn: "" for both its
// files, a recording of the other leg (read_sensor_files). Any other file
// missing is refused by name: a clip whose raw file did not match is damage,
// not a leg left off.
std::array<std::string, kNumSegments> gaittoolbox_files(const GaittoolboxTrial& t, bool raw, GaittoolboxShank shank) {
  const bool second = shank == GaittoolboxShank::LowLeg2;
  const std::array<int, kNumSegments> sensor{0, 1, second ? 5 : 2, 3, second ? 6 : 4};  // kGaittoolboxSensorNames
  const auto absent = [&](Segment s) {
    const int k = sensor[index(s)];
    return t.clip[k].empty() && t.raw[k].empty();
  };
  const bool right_worn = !(absent(Segment::ThighR) && absent(Segment::ShankR));
  const bool left_worn = !(absent(Segment::ThighL) && absent(Segment::ShankL));
  std::array<std::string, kNumSegments> files;
  for (Segment s : kSegments) {
    const int k = sensor[index(s)];
    const bool right = s == Segment::ThighR || s == Segment::ShankR, left = s == Segment::ThighL || s == Segment::ShankL;
    if ((right && !right_worn && left_worn) || (left && !left_worn && right_worn)) continue;
    files[index(s)] = raw ? t.raw[k] : t.clip[k];
    if (files[index(s)].empty())
      throw Error(t.dir + ": trial " + t.name + " has no " + (raw ? "raw file (rawimu/) matching the clip of " : "clip file imu/" + t.name + "-") +
                  kGaittoolboxSensorNames[k] + (raw ? "" : ".csv"));
  }
  return files;
}
}  // namespace

ImuRecording read_gaittoolbox_raw(const GaittoolboxTrial& trial, GaittoolboxShank shank) {
  return read_sensor_files(gaittoolbox_files(trial, true, shank), 100.0);
}

ImuRecording read_gaittoolbox_clip(const GaittoolboxTrial& trial, GaittoolboxShank shank) {
  return read_sensor_files(gaittoolbox_files(trial, false, shank), 100.0);
}

namespace {
const std::string& vicon_file(const GaittoolboxTrial& t) {
  if (t.vicon.empty()) throw Error(t.dir + ": trial " + t.name + " has no Vicon file vicon/" + t.name + ".csv");
  return t.vicon;
}
}  // namespace

ImuRecording read_gaittoolbox_vicon(const GaittoolboxTrial& trial) {
  const std::string& path = vicon_file(trial);
  const Table t = read_table(path, ',', "//", "");
  const std::array<const char*, kNumSegments> names{"qRPV", "qRTH", "qRSK", "qLTH", "qLSK"};
  std::array<std::array<int, 4>, kNumSegments> col{};
  for (Segment s : kSegments)
    for (int k = 0; k < 4; ++k) col[index(s)][k] = column(t, std::string(names[index(s)]) + "_" + std::to_string(k + 1));
  const Eigen::Quaterniond vicon_to_bws(Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitZ()));
  ImuRecording rec;
  rec.source = path;
  rec.warnings = t.warnings;
  long i = 0;
  for (const Row& r : t.rows) {
    require_cells(t, r);
    ImuFrame f;
    f.t_s = static_cast<double>(i++) / 100.0;
    for (Segment s : kSegments) {
      double v[4];
      for (int k = 0; k < 4; ++k) v[k] = number(r.cells[col[index(s)][k]], path, r.line, names[index(s)]);
      Eigen::Quaterniond q = quat_wxyz(v[0], v[1], v[2], v[3]);
      f.valid[index(s)] = accept_quaternion(q, path, r.line, s, rec.warnings);
      f.q_ws[index(s)] = q * vicon_to_bws;
    }
    rec.frames.push_back(f);
    rec.line.push_back(r.line);
  }
  finish(rec, FramesNeeded::AtLeastTwo);
  return rec;
}

std::vector<MarkerFrame> read_gaittoolbox_markers(const GaittoolboxTrial& trial) {
  const std::string& path = vicon_file(trial);
  const Table t = read_table(path, ',', "//", "");
  auto point_columns = [&](const char* name) {
    std::array<int, 3> c{};
    for (int k = 0; k < 3; ++k) c[k] = column(t, std::string(name) + "_" + std::to_string(k + 1));
    return c;
  };
  const std::array<int, 3> pelv = point_columns("PELV"), heel[2] = {point_columns("RTIO"), point_columns("LTIO")},
                           toe[2] = {point_columns("RTOE"), point_columns("LTOE")};
  std::vector<MarkerFrame> out;
  long i = 0;
  for (const Row& r : t.rows) {
    require_cells(t, r);
    auto point = [&](const std::array<int, 3>& c) {
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) {
        p[k] = number(r.cells[c[k]], path, r.line, t.header[c[k]].c_str());
        if (!std::isfinite(p[k])) throw Error(where(path, r.line, "marker " + t.header[c[k]] + " is not finite"));
      }
      return p;
    };
    MarkerFrame f;
    f.t_s = static_cast<double>(i++) / 100.0;
    f.pelvis = point(pelv);
    for (Side side : kSides) {
      f.heel[index(side)] = point(heel[index(side)]);
      f.toe[index(side)] = point(toe[index(side)]);
    }
    out.push_back(f);
  }
  if (out.empty()) throw Error(where(path, t.header_line, "no data rows"));
  return out;
}

}  // namespace bws::kinematics
