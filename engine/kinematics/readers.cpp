#include "kinematics/readers.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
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

// Reads a delimited table. Lines before the header are skipped while they
// start with comment_prefix, or (for .sto) up to and including `end_marker`.
Table read_table(const std::string& path, char delim, const std::string& comment_prefix,
                 const std::string& end_marker) {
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
    saw_anything = saw_anything || !s.empty();
    if (in_header) {
      if (s == end_marker) in_header = false;
      continue;
    }
    if (!comment_prefix.empty() && s.compare(0, comment_prefix.size(), comment_prefix) == 0) continue;
    if (s.empty()) continue;
    if (t.header.empty()) {
      t.header = split(s, delim);
      t.header_line = line;
      continue;
    }
    t.rows.push_back({line, split(s, delim)});
  }
  if (!saw_anything) throw Error(where(path, 0, "file is empty"));
  if (in_header) throw Error(where(path, line, "header has no '" + end_marker + "' line (truncated file?)"));
  if (t.header.empty()) throw Error(where(path, line, "no column header line"));
  return t;
}

int column(const Table& t, const std::string& name) {
  for (size_t i = 0; i < t.header.size(); ++i)
    if (t.header[i] == name) return static_cast<int>(i);
  throw Error(where(t.path, t.header_line, "missing column '" + name + "'"));
}

double number(const std::string& cell, const std::string& path, long line, const std::string& what) {
  const char* b = cell.c_str();
  char* e = nullptr;
  errno = 0;
  const double v = std::strtod(b, &e);
  while (e && (*e == ' ' || *e == '\t')) ++e;
  if (cell.empty() || e == b || *e != '\0' || errno == ERANGE)
    throw Error(where(path, line, what + ": '" + cell + "' is not a number"));
  return v;
}

void require_cells(const Table& t, const Row& r) {
  if (r.cells.size() < t.header.size()) {
    throw Error(where(t.path, r.line, "truncated row: expected " + std::to_string(t.header.size()) +
                                          " columns, got " + std::to_string(r.cells.size())));
  }
}

void finish(ImuRecording& rec) { check_timing(rec); }

}  // namespace

ImuRecording read_sto(const std::string& path) {
  const Table t = read_table(path, '\t', "", "endheader");
  const int tc = column(t, "time");
  const std::array<const char*, kNumSegments> names{"pelvis_imu", "femur_r_imu", "tibia_r_imu",
                                                     "femur_l_imu", "tibia_l_imu"};
  std::array<int, kNumSegments> col{};
  for (Segment s : kSegments) col[index(s)] = column(t, names[index(s)]);
  ImuRecording rec;
  rec.source = path;
  for (const Row& r : t.rows) {
    require_cells(t, r);
    ImuFrame f;
    f.t_s = number(r.cells[tc], path, r.line, "time");
    for (Segment s : kSegments) {
      const std::string& cell = r.cells[col[index(s)]];
      const std::vector<std::string> parts = split(cell, ',');
      if (parts.size() != 4)
        throw Error(where(path, r.line, std::string(names[index(s)]) + ": '" + cell +
                                            "' is not a quaternion w,x,y,z"));
      double v[4];
      for (int k = 0; k < 4; ++k) v[k] = number(parts[k], path, r.line, names[index(s)]);
      f.q_ws[index(s)] = quat_wxyz(v[0], v[1], v[2], v[3]);
      f.valid[index(s)] = accept_quaternion(f.q_ws[index(s)], path, r.line, s, rec.warnings);
    }
    rec.frames.push_back(f);
    rec.line.push_back(r.line);
  }
  finish(rec);
  return rec;
}

namespace {
const char* kComp[4] = {"qw", "qx", "qy", "qz"};
}

ImuRecording read_imu_csv(const std::string& path) {
  const Table t = read_table(path, ',', "#", "");
  const int tc = column(t, "time_s");
  std::array<std::array<int, 4>, kNumSegments> col{};
  for (Segment s : kSegments)
    for (int k = 0; k < 4; ++k) col[index(s)][k] = column(t, std::string(segment_name(s)) + "_" + kComp[k]);
  ImuRecording rec;
  rec.source = path;
  for (const Row& r : t.rows) {
    require_cells(t, r);
    ImuFrame f;
    f.t_s = number(r.cells[tc], path, r.line, "time_s");
    for (Segment s : kSegments) {
      double v[4];
      for (int k = 0; k < 4; ++k) v[k] = number(r.cells[col[index(s)][k]], path, r.line, t.header[col[index(s)][k]]);
      f.q_ws[index(s)] = quat_wxyz(v[0], v[1], v[2], v[3]);
      f.valid[index(s)] = accept_quaternion(f.q_ws[index(s)], path, r.line, s, rec.warnings);
    }
    rec.frames.push_back(f);
    rec.line.push_back(r.line);
  }
  finish(rec);
  return rec;
}

void write_imu_csv(const std::string& path, const ImuRecording& rec) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error(where(path, 0, "cannot open for writing"));
  std::fputs("time_s", f);
  for (Segment s : kSegments)
    for (int k = 0; k < 4; ++k) std::fprintf(f, ",%s_%s", segment_name(s), kComp[k]);
  std::fputc('\n', f);
  for (const ImuFrame& fr : rec.frames) {
    std::fprintf(f, "%.17g", fr.t_s);
    for (Segment s : kSegments) {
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

ImuRecording read_imu_file(const std::string& path) {
  if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".sto") == 0) return read_sto(path);
  return read_imu_csv(path);
}

namespace {

// One gaittoolbox quaternion file per segment, columns named prefix1..prefix4.
ImuRecording read_gaittoolbox_files(const std::array<std::string, kNumSegments>& files,
                                    const std::array<std::string, 4>& qcols, bool packet_time,
                                    const std::string& source) {
  std::array<Table, kNumSegments> tables;
  for (Segment s : kSegments) tables[index(s)] = read_table(files[index(s)], ',', "//", "");
  const size_t n = tables[0].rows.size();
  for (Segment s : kSegments) {
    if (tables[index(s)].rows.size() != n)
      throw Error(where(files[index(s)], 0, "has " + std::to_string(tables[index(s)].rows.size()) +
                                                " rows, " + files[0] + " has " + std::to_string(n)));
  }
  ImuRecording rec;
  rec.source = source;
  std::array<std::array<int, 4>, kNumSegments> col{};
  std::array<int, kNumSegments> pc{};
  for (Segment s : kSegments) {
    for (int k = 0; k < 4; ++k) col[index(s)][k] = column(tables[index(s)], qcols[k]);
    if (packet_time) pc[index(s)] = column(tables[index(s)], "PacketCounter");
  }
  // Xsens packet counters are 16 bit and wrap; each sensor's counter, taken
  // relative to its first row, must advance in step with the pelvis sensor's.
  std::array<long, kNumSegments> first{};
  long wraps = 0, prev = 0;
  for (size_t i = 0; i < n; ++i) {
    ImuFrame f;
    long pelvis_rel = 0;
    for (Segment s : kSegments) {
      const Table& t = tables[index(s)];
      const Row& r = t.rows[i];
      require_cells(t, r);
      if (packet_time) {
        const long c = std::lround(number(r.cells[pc[index(s)]], t.path, r.line, "PacketCounter"));
        if (i == 0) first[index(s)] = c;
        const long rel = ((c - first[index(s)]) % 65536 + 65536) % 65536;
        if (s == Segment::Pelvis) {
          if (rel < prev) wraps += 65536;
          prev = rel;
          pelvis_rel = rel;
          f.t_s = static_cast<double>(rel + wraps) / 100.0;
        } else if (rel != pelvis_rel) {
          throw Error(where(t.path, r.line, "PacketCounter out of step with the pelvis sensor's row"));
        }
      } else if (s == Segment::Pelvis) {
        f.t_s = static_cast<double>(i) / 100.0;
      }
      double v[4];
      for (int k = 0; k < 4; ++k) v[k] = number(r.cells[col[index(s)][k]], t.path, r.line, qcols[k]);
      f.q_ws[index(s)] = quat_wxyz(v[0], v[1], v[2], v[3]);
      f.valid[index(s)] = accept_quaternion(f.q_ws[index(s)], t.path, r.line, s, rec.warnings);
    }
    rec.frames.push_back(f);
    rec.line.push_back(tables[0].rows[i].line);
  }
  finish(rec);
  return rec;
}

}  // namespace

ImuRecording read_gaittoolbox_raw(const std::string& dir, GaittoolboxShank shank) {
  const bool second = shank == GaittoolboxShank::LowLeg2;
  const std::array<const char*, kNumSegments> ids{"00B40B91", "00B40C3C", second ? "00B40C35" : "00B40C47",
                                                   "00B40C45", second ? "00B40BA5" : "00B40C44"};
  std::array<std::string, kNumSegments> files;
  for (Segment s : kSegments) files[index(s)] = dir + "/rawimu/S02-Trial-Walk-1-000_" + ids[index(s)] + ".txt";
  return read_gaittoolbox_files(files, {"Quat_q0", "Quat_q1", "Quat_q2", "Quat_q3"}, true, dir + "/rawimu");
}

ImuRecording read_gaittoolbox_clip(const std::string& dir, GaittoolboxShank shank) {
  const bool second = shank == GaittoolboxShank::LowLeg2;
  const std::array<const char*, kNumSegments> names{"Pelvis", "R_UpLeg", second ? "R_LowLeg2" : "R_LowLeg", "L_UpLeg",
                                                     second ? "L_LowLeg2" : "L_LowLeg"};
  std::array<std::string, kNumSegments> files;
  for (Segment s : kSegments) files[index(s)] = dir + "/imu/S02-Trial-Walk-1-" + names[index(s)] + ".csv";
  return read_gaittoolbox_files(files, {"ori_1", "ori_2", "ori_3", "ori_4"}, false, dir + "/imu");
}

ImuRecording read_gaittoolbox_vicon(const std::string& dir) {
  const std::string path = dir + "/vicon/S02-Trial-Walk-1.csv";
  const Table t = read_table(path, ',', "//", "");
  const std::array<const char*, kNumSegments> names{"qRPV", "qRTH", "qRSK", "qLTH", "qLSK"};
  std::array<std::array<int, 4>, kNumSegments> col{};
  for (Segment s : kSegments)
    for (int k = 0; k < 4; ++k) col[index(s)][k] = column(t, std::string(names[index(s)]) + "_" + std::to_string(k + 1));
  const Eigen::Quaterniond vicon_to_bws(Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitZ()));
  ImuRecording rec;
  rec.source = path;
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
  finish(rec);
  return rec;
}

std::vector<MarkerFrame> read_gaittoolbox_markers(const std::string& dir) {
  const std::string path = dir + "/vicon/S02-Trial-Walk-1.csv";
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
