#include "session/capture/log_export.hpp"

#include <array>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include "bws/csv.hpp"
#include "core/error.hpp"
#include "msgs/csv_format.hpp"
#include "session/capture/log_reader.hpp"

namespace bws {
namespace capture {

namespace fs = std::filesystem;

namespace {

constexpr size_t kFlushBytes = 1 << 20;  // text buffered per file before a write

// One output file, written in large pieces.
class OutFile {
 public:
  explicit OutFile(std::string path) : path_(std::move(path)) {
    f_ = std::fopen(path_.c_str(), "wb");
    if (f_ == nullptr) throw Error("cannot create " + path_ + ": " + std::strerror(errno));
  }
  ~OutFile() {
    if (f_ != nullptr) std::fclose(f_);
  }
  OutFile(const OutFile&) = delete;
  OutFile& operator=(const OutFile&) = delete;

  std::string text;
  void flush_if_full() {
    if (text.size() >= kFlushBytes) flush();
  }
  void flush() {
    if (!text.empty() && std::fwrite(text.data(), 1, text.size(), f_) != text.size())
      throw Error("cannot write " + path_ + ": " + std::strerror(errno));
    text.clear();
  }
  void close() {
    flush();
    const int rc = std::fclose(f_);
    f_ = nullptr;
    if (rc != 0) throw Error("cannot write " + path_ + ": " + std::strerror(errno));
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
};

void collect(const LogReader& log, ExportResult& r) {
  for (const auto& i : log.issues()) r.issues.push_back(i.text);
  r.notes = log.notes();
}

// utime is integral microseconds: six decimals print it exactly.
void put_seconds(std::string& out, int64_t utime) {
  uint64_t us = static_cast<uint64_t>(utime);
  if (utime < 0) {
    out += '-';
    us = ~us + 1;  // magnitude, also for INT64_MIN
  }
  char b[32];
  std::snprintf(b, sizeof b, "%" PRIu64 ".%06" PRIu64, us / 1000000, us % 1000000);
  out += b;
}

template <class Msg>
void header_for(std::string& out, const Msg&) {
  csv::Csv<Msg>::header(out);
}

}  // namespace

ExportResult export_csv(const std::string& log_path, const std::string& out_dir) {
  ExportResult r;
  LogReader log(log_path);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error("cannot create export folder " + out_dir + ": " + ec.message());
  std::array<std::unique_ptr<OutFile>, LogReader::kKnown> files;
  AllMessages msgs;
  RawEvent ev;
  while (log.next(ev)) {
    if (ev.channel_index < 0) continue;
    auto& f = files[static_cast<size_t>(ev.channel_index)];
    log.visit(ev, msgs, [&](const auto& msg) {
      if (!f) {
        f = std::make_unique<OutFile>((fs::path(out_dir) / (std::string(ev.channel) + ".csv")).string());
        header_for(f->text, msg);
      }
      csv::Csv<std::decay_t<decltype(msg)>>::row(f->text, msg);
      ++r.rows;
      f->flush_if_full();
    });
  }
  for (auto& f : files) {
    if (!f) continue;
    f->close();
    r.files.push_back(f->path());
  }
  collect(log, r);
  return r;
}

const std::vector<std::string>& mot_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> v;
    for (const char* side : {"r", "l"}) {
      for (const char* joint : {"hip_flexion_", "hip_adduction_", "hip_rotation_", "knee_angle_", "knee_adduction_",
                                "knee_rotation_"})
        v.push_back(std::string(joint) + side);
    }
    return v;
  }();
  return c;
}

ExportResult export_mot(const std::string& log_path, const std::string& out_file, const std::string& name) {
  ExportResult r;
  LogReader log(log_path);
  std::string rows;
  joint_angles_t m;
  RawEvent ev;
  while (log.next(ev)) {
    if (ev.channel_index != channel_of<joint_angles_t>::index || !log.decode(ev, m)) continue;
    // OpenSim has no "missing" marker a tool honours; a flagged sensor's
    // sample is left out rather than written as a made-up angle.
    if (!m.valid[0] || !m.valid[1]) {
      ++r.skipped_rows;
      continue;
    }
    put_seconds(rows, m.utime);
    for (int side = 0; side < 2; ++side) {
      for (int a = 0; a < 3; ++a) {
        rows += '\t';
        csv::put_double(rows, m.hip_deg[side][a]);
      }
      for (int a = 0; a < 3; ++a) {
        rows += '\t';
        csv::put_double(rows, m.knee_deg[side][a]);
      }
    }
    rows += '\n';
    ++r.rows;
  }
  collect(log, r);
  if (fs::path(out_file).has_parent_path()) {
    std::error_code ec;
    fs::create_directories(fs::path(out_file).parent_path(), ec);
    if (ec) throw Error("cannot create folder for " + out_file + ": " + ec.message());
  }
  OutFile f(out_file);
  f.text = name + "\nversion=1\nnRows=" + std::to_string(r.rows) +
           "\nnColumns=" + std::to_string(mot_columns().size() + 1) + "\ninDegrees=yes\nendheader\ntime";
  for (const auto& c : mot_columns()) f.text += "\t" + c;
  f.text += '\n';
  f.flush();
  f.text = std::move(rows);
  f.close();
  r.files.push_back(out_file);
  return r;
}

}  // namespace capture
}  // namespace bws
