#include "datasets/c3d.hpp"
#include "datasets/model_output_name.hpp"

#include "core/error.hpp"
#include "core/input_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>

namespace bws::datasets {
namespace {

constexpr size_t kBlock = 512;
constexpr int kIntel = 84, kDec = 85, kMips = 86;

// The file in memory, read with bounds checks and in the file's byte order.
// Every read names what it was after, so that a damaged file is refused with
// the offset and the field instead of being read past its end.
class Bytes {
 public:
  Bytes(std::string data, std::string path) : data_(std::move(data)), path_(std::move(path)) {}
  size_t size() const { return data_.size(); }
  const std::string& path() const { return path_; }
  void set_big_endian(bool b) { big_endian_ = b; }

  void need(size_t at, size_t n, const std::string& what) const {
    if (at > data_.size() || n > data_.size() - at)
      throw Error(path_ + ": byte " + std::to_string(at) + " (" + what + ") lies beyond the end of the file (" +
                  std::to_string(data_.size()) + " bytes)");
  }
  uint8_t u8(size_t at, const std::string& what) const {
    need(at, 1, what);
    return static_cast<uint8_t>(data_[at]);
  }
  int8_t i8(size_t at, const std::string& what) const { return static_cast<int8_t>(u8(at, what)); }
  uint16_t u16(size_t at, const std::string& what) const {
    need(at, 2, what);
    const auto b0 = static_cast<uint16_t>(static_cast<uint8_t>(data_[at]));
    const auto b1 = static_cast<uint16_t>(static_cast<uint8_t>(data_[at + 1]));
    return static_cast<uint16_t>(big_endian_ ? (b0 << 8) | b1 : (b1 << 8) | b0);
  }
  int16_t i16(size_t at, const std::string& what) const { return static_cast<int16_t>(u16(at, what)); }
  float f32(size_t at, const std::string& what) const {
    need(at, 4, what);
    uint8_t b[4];
    std::memcpy(b, data_.data() + at, 4);
    if (big_endian_) std::reverse(b, b + 4);
    float v;
    std::memcpy(&v, b, 4);  // IEEE-754 single, little-endian after the swap (the host's order)
    return v;
  }
  std::string text(size_t at, size_t n, const std::string& what) const {
    need(at, n, what);
    return data_.substr(at, n);
  }

 private:
  std::string data_, path_;
  bool big_endian_ = false;
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string trim_label(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return {};
  const size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

struct Parameter {
  int type = 0;               // -1 char, 1 byte, 2 int16, 4 float
  std::vector<size_t> dims;   // as stored: the first dimension varies fastest
  size_t data_at = 0;
  size_t count() const {
    size_t n = 1;
    for (size_t d : dims) n *= d;
    return n;
  }
};

// Groups and parameters by "GROUP:NAME" (upper case).
class Parameters {
 public:
  Parameters(const Bytes& b, size_t section_at) : b_(b) { parse(section_at); }

  const Parameter* find(const std::string& group_and_name) const {
    const auto it = by_name_.find(group_and_name);
    return it == by_name_.end() ? nullptr : &it->second;
  }
  // The first value of a numeric parameter, as a double; nullopt if absent.
  std::optional<double> number(const std::string& key) const {
    const Parameter* p = find(key);
    if (p == nullptr || p->count() == 0) return std::nullopt;
    const std::string what = "parameter " + key;
    switch (p->type) {
      case 1: return b_.u8(p->data_at, what);
      case 2: return b_.i16(p->data_at, what);
      case 4: return b_.f32(p->data_at, what);
      default: throw Error(b_.path() + ": parameter " + key + " is not a number (type " + std::to_string(p->type) + ")");
    }
  }
  // A count or block number (POINT:USED, FRAMES, DATA_START): the
  // specification's int16 words are unsigned, so one is read as such (a
  // float, as some writers store FRAMES, as it is); nullopt if absent.
  std::optional<double> count(const std::string& key) const {
    const Parameter* p = find(key);
    if (p == nullptr || p->count() == 0) return std::nullopt;
    if (p->type == 2) return b_.u16(p->data_at, "parameter " + key);
    return number(key);
  }
  // A CHAR parameter of [length, count] (or one string of [length]).
  std::vector<std::string> strings(const std::string& key) const {
    const Parameter* p = find(key);
    if (p == nullptr) return {};
    if (p->type != -1) throw Error(b_.path() + ": parameter " + key + " is not text (type " + std::to_string(p->type) + ")");
    const size_t len = p->dims.empty() ? 1 : p->dims[0];
    size_t n = 1;
    for (size_t i = 1; i < p->dims.size(); ++i) n *= p->dims[i];
    std::vector<std::string> out;
    for (size_t i = 0; i < n && len > 0; ++i) out.push_back(trim_label(b_.text(p->data_at + i * len, len, "parameter " + key)));
    return out;
  }

 private:
  void parse(size_t section_at) {
    const size_t blocks = b_.u8(section_at + 2, "number of parameter blocks");
    const size_t end = std::min(b_.size(), section_at + std::max<size_t>(blocks, 1) * kBlock);
    std::map<int, std::string> group_names;
    std::vector<std::pair<int, std::pair<std::string, Parameter>>> params;
    size_t at = section_at + 4;
    for (int record = 0; at + 2 <= end; ++record) {
      if (record > 100000) throw Error(b_.path() + ": more than 100000 parameter records: the section is damaged");
      const int name_len = std::abs(static_cast<int>(b_.i8(at, "parameter record name length")));
      if (name_len == 0) break;  // the end of the records
      const int id = b_.i8(at + 1, "parameter record group id");
      const std::string where = "the parameter record at byte " + std::to_string(at);
      const std::string name = upper(b_.text(at + 2, static_cast<size_t>(name_len), where + " (its name)"));
      const size_t next_field = at + 2 + static_cast<size_t>(name_len);
      // An unsigned count of bytes from this field to the next record; 0 ends the section.
      const size_t next = b_.u16(next_field, where + " (its offset to the next record)");
      if (next_field + 2 > end) throw Error(b_.path() + ": " + where + " runs past the parameter section");
      if (id < 0) {
        group_names[-id] = name;
      } else if (id > 0) {
        Parameter p;
        p.type = b_.i8(next_field + 2, where + " (its data type)");
        if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4)
          throw Error(b_.path() + ": " + where + " (" + name + ") has data type " + std::to_string(p.type) +
                      ", not -1, 1, 2 or 4");
        const size_t ndim = b_.u8(next_field + 3, where + " (its number of dimensions)");
        for (size_t d = 0; d < ndim; ++d) p.dims.push_back(b_.u8(next_field + 4 + d, where + " (its dimensions)"));
        p.data_at = next_field + 4 + ndim;
        const size_t bytes = static_cast<size_t>(std::abs(p.type)) * p.count();
        if (p.data_at + bytes > end)
          throw Error(b_.path() + ": " + where + " (" + name + ", " + std::to_string(bytes) +
                      " bytes of data) runs past the parameter section");
        params.push_back({id, {name, p}});
      }
      if (next == 0) break;  // the last record
      at = next_field + next;
    }
    for (auto& [id, np] : params) {
      const auto g = group_names.find(id);
      // A parameter of a group that has no group record is still named by id.
      const std::string group = g == group_names.end() ? "#" + std::to_string(id) : g->second;
      by_name_.emplace(group + ":" + np.first, np.second);
    }
  }

  const Bytes& b_;
  std::map<std::string, Parameter> by_name_;
};

// The number of frames, as the C3D specification's frame-count appendix
// reads it: POINT:FRAMES (an int16 read unsigned, or a float); at 65535,
// POINT:LONG_FRAMES (float) or TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD
// (each two unsigned words, low word first) if the file has them; without
// POINT:FRAMES, the header's first..last frame.
size_t frame_count(const Bytes& b, const Parameters& params, long first, long last) {
  const std::optional<double> frames = params.count("POINT:FRAMES");
  if (!frames) return last >= first ? static_cast<size_t>(last - first + 1) : 0;
  double v = *frames;
  if (v == 65535) {
    const Parameter* s = params.find("TRIAL:ACTUAL_START_FIELD");
    const Parameter* e = params.find("TRIAL:ACTUAL_END_FIELD");
    if (const auto l = params.number("POINT:LONG_FRAMES")) {
      v = *l;
    } else if (s != nullptr && e != nullptr && s->type == 2 && e->type == 2 && s->count() >= 2 && e->count() >= 2) {
      auto field = [&](const Parameter* q, const char* what) {
        return static_cast<double>(b.u16(q->data_at, what)) + 65536.0 * b.u16(q->data_at + 2, what);
      };
      v = field(e, "TRIAL:ACTUAL_END_FIELD") - field(s, "TRIAL:ACTUAL_START_FIELD") + 1;
    }
  }
  if (!(v >= 0 && v < 1e9)) throw Error(b.path() + ": the frame count (POINT:FRAMES) is " + std::to_string(v));
  return static_cast<size_t>(v);
}

std::string read_all(const std::string& path) {
  require_regular_file(path, path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open (missing or unreadable)");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

bool has_c3d_extension(const std::string& path) {
  return path.size() >= 4 && upper(path.substr(path.size() - 4)) == ".C3D";
}

int C3dFile::find(std::string_view name) const { return find_model_output(labels, name, path, "point"); }

C3dFile read_c3d(const std::string& path) {
  Bytes b(read_all(path), path);
  if (b.size() < kBlock) throw Error(path + ": " + std::to_string(b.size()) + " bytes: too short for a C3D file (its header is 512)");
  if (b.u8(1, "header key") != 0x50)
    throw Error(path + ": not a C3D file (its second byte is " + std::to_string(b.u8(1, "header key")) + ", not 80)");
  const size_t param_block = b.u8(0, "parameter section block");
  if (param_block < 2) throw Error(path + ": the header puts the parameter section in block " + std::to_string(param_block) + ", not after the header");
  const size_t section_at = (param_block - 1) * kBlock;
  const int processor = b.u8(section_at + 3, "processor type");
  if (processor == kDec)
    throw Error(path + ": processor type 85 (DEC): its floating-point format is not read here; export the file with "
                       "Intel (PC) byte order");
  if (processor != kIntel && processor != kMips)
    throw Error(path + ": processor type " + std::to_string(processor) + " is not 84 (Intel) or 86 (MIPS)");
  b.set_big_endian(processor == kMips);
  const Parameters params(b, section_at);

  C3dFile f;
  f.path = path;
  const size_t header_points = b.u16(2, "header: number of points");
  const size_t analog_per_frame = b.u16(4, "header: analog values per frame");
  f.first_frame = b.u16(6, "header: first frame");
  const long last_frame = b.u16(8, "header: last frame");
  const double header_scale = b.f32(12, "header: scale");
  const size_t header_data_block = b.u16(16, "header: data start");
  const double header_rate = b.f32(20, "header: frame rate");

  const double used = params.count("POINT:USED").value_or(static_cast<double>(header_points));
  if (!(used >= 0 && used <= 65535)) throw Error(path + ": POINT:USED is " + std::to_string(used));
  const size_t points = static_cast<size_t>(used);
  const double scale = params.number("POINT:SCALE").value_or(header_scale);
  f.rate_hz = params.number("POINT:RATE").value_or(header_rate);
  if (!(std::isfinite(f.rate_hz) && f.rate_hz > 0 && f.rate_hz < 1e6))
    throw Error(path + ": point rate " + std::to_string(f.rate_hz) + " Hz is not a sampling rate");
  if (!std::isfinite(scale) || scale == 0) throw Error(path + ": POINT:SCALE is " + std::to_string(scale));
  const size_t frames = frame_count(b, params, f.first_frame, last_frame);
  size_t data_block = header_data_block;
  if (const auto d = params.count("POINT:DATA_START"); d && *d >= 1 && *d <= 65535) data_block = static_cast<size_t>(*d);
  if (data_block <= param_block)
    throw Error(path + ": the data section starts at block " + std::to_string(data_block) +
                ", not after the parameter section (block " + std::to_string(param_block) + ")");

  // LABELS holds up to 255; LABELS2, LABELS3, ... continue the one list.
  for (int k = 1; k < 300; ++k) {
    const std::string key = k == 1 ? "POINT:LABELS" : "POINT:LABELS" + std::to_string(k);
    if (params.find(key) == nullptr) break;
    const std::vector<std::string> l = params.strings(key);
    f.labels.insert(f.labels.end(), l.begin(), l.end());
  }
  if (f.labels.size() < points)
    throw Error(path + ": POINT:USED is " + std::to_string(points) + " but POINT:LABELS names " +
                std::to_string(f.labels.size()) + " points");
  f.labels.resize(points);
  if (const auto u = params.strings("POINT:UNITS"); !u.empty()) f.units = u[0];

  // Per frame: each point's X, Y, Z and residual word, then the analog
  // values, all as int16 (scaled) or all as float (scale < 0).
  const bool floats = scale < 0;
  const size_t word = floats ? 4 : 2;
  const size_t frame_bytes = (points * 4 + analog_per_frame) * word;
  const size_t data_at = (data_block - 1) * kBlock;
  size_t readable = frame_bytes == 0 ? 0 : frames;  // no point or analog values: nothing to read
  if (frame_bytes > 0) {
    const size_t available = b.size() > data_at ? (b.size() - data_at) / frame_bytes : 0;
    if (available < frames) {
      f.warnings.push_back(path + ": the data section ends inside frame " + std::to_string(available + 1) + " of " +
                           std::to_string(frames) + " (the file is cut off?); " + std::to_string(available) +
                           " whole frames read");
      readable = available;
    }
  }
  f.frames = readable;
  f.xyz.assign(readable * points * 3, NAN);
  const double unit = std::abs(scale);
  for (size_t fr = 0; fr < readable; ++fr) {
    for (size_t p = 0; p < points; ++p) {
      const size_t at = data_at + fr * frame_bytes + p * 4 * word;
      const double residual = floats ? b.f32(at + 3 * word, "point data") : b.i16(at + 3 * word, "point data");
      if (residual < 0) continue;  // not seen in this frame
      for (int k = 0; k < 3; ++k) {
        const size_t c = at + static_cast<size_t>(k) * word;
        const double v = floats ? b.f32(c, "point data") : b.i16(c, "point data") * unit;
        f.xyz[(fr * points + p) * 3 + static_cast<size_t>(k)] = static_cast<float>(v);
      }
    }
  }
  return f;
}

}  // namespace bws::datasets
