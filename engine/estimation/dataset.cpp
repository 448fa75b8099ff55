#include "estimation/dataset.hpp"
#include "core/text.hpp"
#include "core/input_file.hpp"

#include "core/error.hpp"
#include "core/sha256.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

namespace bws::estimation {
namespace {

constexpr size_t kHashBytes = std::tuple_size_v<Sha256Digest>;
// magic + version + header length; then the header, then n_pairs (u64).
constexpr size_t kPrefixBytes = kDatasetMagicBytes + 4 + 4;

// Explicit little-endian encoding, independent of the host's byte order.
void put_u32(std::vector<unsigned char>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<unsigned char>(v >> (8 * i)));
}
void put_u64(std::vector<unsigned char>& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<unsigned char>(v >> (8 * i)));
}
void put_f32(std::vector<unsigned char>& b, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  put_u32(b, v);
}
uint32_t get_u32(const unsigned char* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p[i]) << (8 * i);
  return v;
}
uint64_t get_u64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}
float get_f32(const unsigned char* p) {
  const uint32_t v = get_u32(p);
  float f;
  std::memcpy(&f, &v, 4);
  return f;
}

std::vector<unsigned char> read_bytes(const std::string& path) {
  require_regular_file(path, path + ": dataset file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open dataset file (missing or unreadable)");
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Visits every float field of a pair with its name, in record order.
template <class F>
void for_each_float(const CyclePair& p, F&& f) {
  f("speed_mps", -1, p.speed_mps);
  f("height_m", -1, p.height_m);
  f("leg_ratio", -1, p.leg_ratio);
  f("duration_s", -1, p.duration_s);
  f("next_duration_s", -1, p.next_duration_s);
  for (int i = 0; i < kCyclePoints; ++i) f("hip_flexion_deg", i, p.hip_flexion_deg[static_cast<size_t>(i)]);
  for (int i = 0; i < kCyclePoints; ++i) f("knee_flexion_deg", i, p.knee_flexion_deg[static_cast<size_t>(i)]);
  for (int i = 0; i < kCyclePoints; ++i) f("com_next", i, p.com_next[static_cast<size_t>(i)]);
}

std::string field_name(const char* name, int i) {
  return i < 0 ? std::string(name) : std::string(name) + "[" + std::to_string(i) + "]";
}


// "nan", "inf" or "-inf" if f is not finite, else empty.
std::string non_finite(float f) {
  if (std::isnan(f)) return "nan";
  if (std::isinf(f)) return f > 0 ? "inf" : "-inf";
  return {};
}

void encode(std::vector<unsigned char>& b, const CyclePair& p) {
  put_u32(b, static_cast<uint32_t>(p.subject));
  b.push_back(static_cast<unsigned char>(p.profile));
  b.push_back(p.side);
  b.push_back(0);
  b.push_back(0);
  put_u32(b, static_cast<uint32_t>(p.cycle));
  for_each_float(p, [&](const char*, int, float v) { put_f32(b, v); });
}

CyclePair decode(const unsigned char* r) {
  CyclePair p;
  p.subject = static_cast<int32_t>(get_u32(r));
  p.profile = static_cast<SubjectProfile>(r[4]);
  p.side = r[5];
  p.cycle = static_cast<int32_t>(get_u32(r + 8));
  const unsigned char* f = r + 12;
  auto next = [&f]() {
    const float v = get_f32(f);
    f += 4;
    return v;
  };
  p.speed_mps = next();
  p.height_m = next();
  p.leg_ratio = next();
  p.duration_s = next();
  p.next_duration_s = next();
  for (auto& v : p.hip_flexion_deg) v = next();
  for (auto& v : p.knee_flexion_deg) v = next();
  for (auto& v : p.com_next) v = next();
  return p;
}

}  // namespace

const char* profile_name(SubjectProfile p) {
  switch (p) {
    case SubjectProfile::Healthy: return "healthy";
    case SubjectProfile::HemiplegicIII: return "hemiplegic_III";
    case SubjectProfile::HemiplegicIV: return "hemiplegic_IV";
    case SubjectProfile::Recorded: return "recorded";
  }
  return "unknown";
}

void validate(const Dataset& d, const std::string& source) {
  if (d.pairs.empty()) throw Error(source + ": empty dataset (no cycle pairs)");
  for (size_t i = 0; i < d.pairs.size(); ++i) {
    const CyclePair& p = d.pairs[i];
    const std::string at = source + ": pair " + std::to_string(i) + " (subject " + std::to_string(p.subject) +
                           ", cycle " + std::to_string(p.cycle) + "): ";
    for_each_float(p, [&](const char* name, int k, float v) {
      const std::string bad = non_finite(v);
      if (!bad.empty()) throw Error(at + field_name(name, k) + " is " + bad);
    });
    auto range = [&](const char* name, float v, double lo, double hi, const char* unit) {
      if (v < lo || v > hi)
        throw Error(at + name + " = " + formatted("%.9g", v) + unit + " is outside " + formatted("%.9g", lo) + ".." + formatted("%.9g", hi) + unit);
    };
    if (!(p.duration_s > 0)) throw Error(at + "duration_s = " + formatted("%.9g", p.duration_s) + " s is not positive");
    if (!(p.next_duration_s > 0))
      throw Error(at + "next_duration_s = " + formatted("%.9g", p.next_duration_s) + " s is not positive");
    range("speed_mps", p.speed_mps, 0.1, 3.0, " m/s");
    range("height_m", p.height_m, 0.5, 2.5, " m");
    range("leg_ratio", p.leg_ratio, 0.3, 0.7, "");
    if (p.side > 1) throw Error(at + "side = " + std::to_string(p.side) + " is not 0 (right) or 1 (left)");
    if (static_cast<unsigned>(p.profile) > static_cast<unsigned>(SubjectProfile::Recorded))
      throw Error(at + "profile = " + std::to_string(static_cast<unsigned>(p.profile)) + " is not a known profile");
  }
}

void save_dataset(const std::string& path, const Dataset& d) {
  validate(d, path);
  // Parsing and re-dumping gives a canonical header (sorted keys, no spaces),
  // so the same provenance always gives the same bytes.
  std::string header;
  try {
    header = nlohmann::json::parse(d.header_json).dump();
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": dataset header is not valid JSON: " + e.what());
  }
  std::vector<unsigned char> b;
  b.reserve(kPrefixBytes + header.size() + 8 + d.pairs.size() * kRecordBytes + kHashBytes);
  b.insert(b.end(), kDatasetMagic, kDatasetMagic + kDatasetMagicBytes);
  put_u32(b, kDatasetVersion);
  put_u32(b, static_cast<uint32_t>(header.size()));
  b.insert(b.end(), header.begin(), header.end());
  put_u64(b, d.pairs.size());
  for (const CyclePair& p : d.pairs) encode(b, p);
  const auto h = sha256(b.data(), b.size());
  b.insert(b.end(), h.begin(), h.end());
  // Write to a temporary and rename so a crash never leaves a half file under the real name.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path + ": cannot write dataset file");
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    out.close();
    if (!out) throw Error(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error(path + ": cannot rename " + tmp + " into place");
}

Dataset load_dataset(const std::string& path) {
  const std::vector<unsigned char> b = read_bytes(path);
  auto truncated = [&](size_t expected) {
    return Error(path + ": truncated dataset file: expected " + std::to_string(expected) + " bytes, found " +
                 std::to_string(b.size()));
  };
  if (b.size() < kDatasetMagicBytes || std::memcmp(b.data(), kDatasetMagic, kDatasetMagicBytes) != 0)
    throw Error(path + ": not a bws dataset (bad magic; expected \"BWSDS\\n\")");
  if (b.size() < kPrefixBytes) throw truncated(kPrefixBytes + 8 + kHashBytes);
  const uint32_t version = get_u32(b.data() + kDatasetMagicBytes);
  if (version != kDatasetVersion)
    throw Error(path + ": unsupported dataset version " + std::to_string(version) + " (this build reads version " +
                std::to_string(kDatasetVersion) + ")");
  const size_t header_bytes = get_u32(b.data() + kDatasetMagicBytes + 4);
  const size_t count_at = kPrefixBytes + header_bytes;
  if (b.size() < count_at + 8) throw truncated(count_at + 8 + kHashBytes);
  const uint64_t n = get_u64(b.data() + count_at);
  // Guard the multiplication: a corrupted count must not overflow the size.
  if (n > b.size() / kRecordBytes)
    throw Error(path + ": truncated dataset file: the header declares " + std::to_string(n) + " records of " +
                std::to_string(kRecordBytes) + " bytes, found " + std::to_string(b.size()) + " bytes in all");
  const size_t records_at = count_at + 8;
  const size_t expected = records_at + static_cast<size_t>(n) * kRecordBytes + kHashBytes;
  if (b.size() < expected) throw truncated(expected);
  if (b.size() > expected)
    throw Error(path + ": " + std::to_string(b.size() - expected) + " unexpected bytes after the checksum (expected " +
                std::to_string(expected) + " bytes, found " + std::to_string(b.size()) + ")");
  const auto h = sha256(b.data(), expected - kHashBytes);
  if (std::memcmp(h.data(), b.data() + expected - kHashBytes, kHashBytes) != 0)
    throw Error(path + ": checksum mismatch (SHA-256 of the content differs from the stored one: file altered or corrupted)");
  Dataset d;
  d.header_json.assign(reinterpret_cast<const char*>(b.data() + kPrefixBytes), header_bytes);
  if (!nlohmann::json::accept(d.header_json)) throw Error(path + ": dataset header is not valid JSON");
  d.pairs.reserve(static_cast<size_t>(n));
  for (uint64_t i = 0; i < n; ++i) {
    d.pairs.push_back(decode(b.data() + records_at + static_cast<size_t>(i) * kRecordBytes));
    for_each_float(d.pairs.back(), [&](const char* name, int k, float v) {
      const std::string bad = non_finite(v);
      if (!bad.empty())
        throw Error(path + ": record " + std::to_string(i) + ": field " + field_name(name, k) + " is " + bad);
    });
  }
  validate(d, path);
  return d;
}

std::string dataset_hash(const std::string& path) {
  const std::vector<unsigned char> b = read_bytes(path);
  const auto h = sha256(b.data(), b.size());
  return to_hex(h.data(), h.size());
}

void write_dataset_csv(const std::string& path, const Dataset& d) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error(path + ": cannot write CSV");
  std::fputs("subject,profile,side,cycle,speed_mps,height_m,leg_ratio,duration_s,next_duration_s", f);
  for (const char* name : {"hip_flexion_deg_", "knee_flexion_deg_", "com_next_"})
    for (int i = 0; i < kCyclePoints; ++i) std::fprintf(f, ",%s%d", name, i);
  std::fputc('\n', f);
  for (const CyclePair& p : d.pairs) {
    // %.9g round-trips a float exactly.
    std::fprintf(f, "%d,%s,%s,%d,%.9g,%.9g,%.9g,%.9g,%.9g", p.subject, profile_name(p.profile), p.side ? "l" : "r",
                 p.cycle, p.speed_mps, p.height_m, p.leg_ratio, p.duration_s, p.next_duration_s);
    for (const auto* a : {&p.hip_flexion_deg, &p.knee_flexion_deg, &p.com_next})
      for (float v : *a) std::fprintf(f, ",%.9g", v);
    std::fputc('\n', f);
  }
  const bool failed = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed) throw Error(path + ": write failed");
}

std::vector<int32_t> dataset_subjects(const Dataset& d) {
  std::set<int32_t> s;
  for (const CyclePair& p : d.pairs) s.insert(p.subject);
  return {s.begin(), s.end()};
}

Dataset select_subjects(const Dataset& d, const std::vector<int32_t>& subjects) {
  const std::set<int32_t> keep(subjects.begin(), subjects.end());
  Dataset out;
  out.header_json = d.header_json;
  for (const CyclePair& p : d.pairs)
    if (keep.count(p.subject)) out.pairs.push_back(p);
  return out;
}

std::vector<int32_t> shared_subjects(const Dataset& a, const Dataset& b) {
  const std::vector<int32_t> sa = dataset_subjects(a), sb = dataset_subjects(b);
  std::vector<int32_t> both;
  std::set_intersection(sa.begin(), sa.end(), sb.begin(), sb.end(), std::back_inserter(both));
  return both;
}

void require_disjoint_subjects(const Dataset& a, const Dataset& b, const std::string& what) {
  const std::vector<int32_t> both = shared_subjects(a, b);
  if (both.empty()) return;
  std::ostringstream s;
  s << what << ": subject" << (both.size() > 1 ? "s " : " ");
  for (size_t i = 0; i < both.size(); ++i) s << (i ? ", " : "") << both[i];
  s << (both.size() > 1 ? " appear" : " appears") << " in both sets";
  throw Error(s.str());
}

}  // namespace bws::estimation
