#pragma once
// A C3D writer for the tests of the reader (c3d.hpp): byte by byte as the C3D
// specification lays a file out (c3d.org: the header's words, the parameter
// records with their next-record offsets, the point and analog data of each
// frame), in either byte order and either number format, so that the reader
// is checked against files it did not write itself.

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace bws::datasets::test {

struct C3dSpec {
  bool big_endian = false;  // processor type 86 (MIPS) instead of 84 (Intel)
  bool floats = true;       // float point data (negative POINT:SCALE) or int16 scaled by `scale`
  double scale = 0.01;      // |POINT:SCALE|
  float rate_hz = 100;
  long first_frame = 1;
  size_t frames = 0;
  std::vector<std::string> labels;
  size_t label_length = 32;
  size_t labels_in_first = 255;     // how many go to POINT:LABELS before LABELS2 continues
  size_t analog_channels = 2, analog_samples = 10;  // per channel per frame
  bool groups_last = false;         // parameter records before their group records
  int processor = 0;                // 0: from big_endian; else written as given
  bool zero_offset_end = true;      // the last record's next-offset is 0 (else a 0-length name ends them)
  std::function<std::array<float, 3>(size_t frame, size_t point)> value;
  std::function<bool(size_t frame, size_t point)> seen = [](size_t, size_t) { return true; };
};

class C3dBytes {
 public:
  explicit C3dBytes(bool big_endian) : big_(big_endian) {}
  std::string bytes;
  void u8(unsigned v) { bytes.push_back(static_cast<char>(v & 0xFF)); }
  void i8(int v) { u8(static_cast<unsigned>(static_cast<uint8_t>(static_cast<int8_t>(v)))); }
  void u16(unsigned v) {
    const unsigned lo = v & 0xFF, hi = (v >> 8) & 0xFF;
    if (big_) { u8(hi); u8(lo); } else { u8(lo); u8(hi); }
  }
  void i16(int v) { u16(static_cast<unsigned>(static_cast<uint16_t>(static_cast<int16_t>(v)))); }
  void f32(float v) {
    uint8_t b[4];
    std::memcpy(b, &v, 4);  // the test host is little-endian, as the reader assumes
    if (big_) for (int i = 3; i >= 0; --i) u8(b[i]);
    else for (int i = 0; i < 4; ++i) u8(b[i]);
  }
  void text(const std::string& s, size_t width) {
    for (size_t i = 0; i < width; ++i) u8(i < s.size() ? static_cast<unsigned char>(s[i]) : ' ');
  }
  void pad_to_block() {
    while (bytes.size() % 512 != 0) u8(0);
  }

 private:
  bool big_;
};

// One parameter: type -1 char, 2 int16, 4 float; dims as stored; data as bytes in file order.
struct C3dParam {
  int group;
  std::string name;
  int type;
  std::vector<unsigned> dims;
  std::string data;
};

inline std::string write_c3d(const C3dSpec& s) {
  const size_t points = s.labels.size();
  const size_t analog_per_frame = s.analog_channels * s.analog_samples;
  auto encoded = [&](const std::function<void(C3dBytes&)>& f) {
    C3dBytes b(s.big_endian);
    f(b);
    return b.bytes;
  };
  std::vector<C3dParam> params;
  params.push_back({1, "USED", 2, {}, encoded([&](C3dBytes& b) { b.i16(static_cast<int>(points)); })});
  params.push_back({1, "SCALE", 4, {}, encoded([&](C3dBytes& b) { b.f32(static_cast<float>(s.floats ? -s.scale : s.scale)); })});
  params.push_back({1, "RATE", 4, {}, encoded([&](C3dBytes& b) { b.f32(s.rate_hz); })});
  params.push_back({1, "FRAMES", 2, {}, encoded([&](C3dBytes& b) { b.u16(static_cast<unsigned>(s.frames)); })});
  const size_t first = std::min(points, s.labels_in_first);
  auto labels = [&](size_t from, size_t to) {
    return encoded([&](C3dBytes& b) {
      for (size_t i = from; i < to; ++i) b.text(s.labels[i], s.label_length);
    });
  };
  params.push_back({1, "LABELS", -1, {static_cast<unsigned>(s.label_length), static_cast<unsigned>(first)}, labels(0, first)});
  if (points > first)
    params.push_back({1, "LABELS2", -1, {static_cast<unsigned>(s.label_length), static_cast<unsigned>(points - first)},
                      labels(first, points)});
  params.push_back({1, "UNITS", -1, {2}, "mm"});
  params.push_back({2, "USED", 2, {}, encoded([&](C3dBytes& b) { b.i16(static_cast<int>(s.analog_channels)); })});
  // DATA_START is filled in once the section's size is known.
  params.push_back({1, "DATA_START", 2, {}, std::string(2, '\0')});

  auto section = [&](unsigned data_start) {
    C3dBytes b(s.big_endian);
    b.u8(1);
    b.u8(0x50);
    b.u8(0);  // block count, set below
    b.u8(static_cast<unsigned>(s.processor != 0 ? s.processor : (s.big_endian ? 86 : 84)));
    size_t last_offset_at = 0;
    auto group = [&](int id, const std::string& name) {
      b.i8(static_cast<int>(name.size()));
      b.i8(-id);
      b.text(name, name.size());
      last_offset_at = b.bytes.size();
      const std::string desc = name + " group";
      b.u16(static_cast<unsigned>(2 + 1 + desc.size()));
      b.u8(static_cast<unsigned>(desc.size()));
      b.text(desc, desc.size());
    };
    auto param = [&](const C3dParam& p) {
      b.i8(-static_cast<int>(p.name.size()));  // locked, as many writers mark them
      b.i8(p.group);
      b.text(p.name, p.name.size());
      last_offset_at = b.bytes.size();
      std::string data = p.data;
      if (p.name == "DATA_START") data = encoded([&](C3dBytes& e) { e.u16(data_start); });
      const std::string desc = "d";
      b.u16(static_cast<unsigned>(2 + 1 + 1 + p.dims.size() + data.size() + 1 + desc.size()));
      b.i8(p.type);
      b.u8(static_cast<unsigned>(p.dims.size()));
      for (unsigned d : p.dims) b.u8(d);
      b.bytes += data;
      b.u8(static_cast<unsigned>(desc.size()));
      b.text(desc, desc.size());
    };
    if (!s.groups_last) { group(1, "POINT"); group(2, "ANALOG"); }
    for (const auto& p : params) param(p);
    if (s.groups_last) { group(1, "POINT"); group(2, "ANALOG"); }
    if (s.zero_offset_end) {
      b.bytes[last_offset_at] = 0;  // the specification's end: the last record points nowhere
      b.bytes[last_offset_at + 1] = 0;
    } else {
      b.u8(0);  // a record with a 0-length name, which some writers end with
      b.u8(0);
    }
    b.pad_to_block();
    b.bytes[2] = static_cast<char>(b.bytes.size() / 512);
    return b.bytes;
  };
  std::string probe = section(0);
  const unsigned data_start = static_cast<unsigned>(2 + probe.size() / 512);
  const std::string params_bytes = section(data_start);

  C3dBytes h(s.big_endian);
  h.u8(2);
  h.u8(0x50);
  h.u16(static_cast<unsigned>(points));
  h.u16(static_cast<unsigned>(analog_per_frame));
  h.u16(static_cast<unsigned>(s.first_frame));
  h.u16(static_cast<unsigned>(s.first_frame + static_cast<long>(s.frames) - 1));
  h.u16(10);
  h.f32(static_cast<float>(s.floats ? -s.scale : s.scale));
  h.u16(data_start);
  h.u16(static_cast<unsigned>(s.analog_samples));
  h.f32(s.rate_hz);
  h.pad_to_block();

  C3dBytes d(s.big_endian);
  for (size_t f = 0; f < s.frames; ++f) {
    for (size_t p = 0; p < points; ++p) {
      const std::array<float, 3> v = s.value(f, p);
      const bool seen = s.seen(f, p);
      for (int k = 0; k < 3; ++k) {
        if (s.floats) d.f32(seen ? v[k] : 0.0f);
        else {
          const long q = seen ? std::lround(v[k] / s.scale) : 0;
          if (q < -32768 || q > 32767) throw std::logic_error("c3d_writer: a value does not fit int16 at this scale");
          d.i16(static_cast<int>(q));
        }
      }
      // Residual word: cameras 1-3 in the high byte, residual 2 in the low; -1 = not seen.
      if (s.floats) d.f32(seen ? static_cast<float>(0x0E02) : -1.0f);
      else d.i16(seen ? 0x0E02 : -1);
    }
    for (size_t a = 0; a < analog_per_frame; ++a) {
      if (s.floats) d.f32(static_cast<float>(a) * 0.5f - 3.0f);
      else d.i16(static_cast<int>(a) * 7 - 20);
    }
  }
  return h.bytes + params_bytes + d.bytes;
}

}  // namespace bws::datasets::test
