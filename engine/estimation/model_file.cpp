#include "estimation/model_file.hpp"

#include "core/error.hpp"
#include "core/input_file.hpp"
#include "core/sha256.hpp"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <vector>
#include <fstream>
#include <iterator>

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "model files are little-endian; add byte swapping");

namespace bws::estimation {
namespace {

constexpr char kModelFormat[] = "bws-lstm";
constexpr char kModelOutput[] = "com_height_over_body_height";
// The header entries load_model checks (save_model writes them).
nlohmann::json model_features() { return {"leg_ratio", "speed_mps", "hip_flexion_deg", "knee_flexion_deg"}; }

constexpr size_t kMagicLen = 8, kHashLen = std::tuple_size_v<Sha256Digest>;

template <typename U>
void put(std::string& s, U v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <typename U>
U get(const std::string& s, size_t at) {
  U v;
  std::memcpy(&v, s.data() + at, sizeof v);
  return v;
}

std::string read_bytes(const std::string& path, const char* what) {
  require_regular_file(path, std::string(what) + " " + path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(std::string(what) + " " + path + ": cannot open (" + std::strerror(errno) + ")");
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace

void write_container(const std::string& path, const char* magic, const std::string& json,
                     const std::vector<float>& payload, uint32_t version) {
  if (version < kModelFileVersionOldest || version > kModelFileVersion)
    throw Error("write_container " + path + ": version " + std::to_string(version) + " is not one this build writes");
  std::string s(magic, kMagicLen);
  put<uint32_t>(s, version);
  put<uint32_t>(s, static_cast<uint32_t>(json.size()));
  s += json;
  put<uint64_t>(s, payload.size());
  s.append(reinterpret_cast<const char*>(payload.data()), payload.size() * sizeof(float));
  const Sha256Digest h = sha256(s.data(), s.size());
  s.append(reinterpret_cast<const char*>(h.data()), kHashLen);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw Error("cannot write " + tmp + " (" + std::strerror(errno) + ")");
    f.write(s.data(), static_cast<std::streamsize>(s.size()));
    f.flush();
    if (!f) throw Error("write failed: " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw Error("cannot rename " + tmp + " to " + path + " (" + std::strerror(errno) + ")");
}

Container read_container(const std::string& path, const char* magic, const char* what) {
  const std::string s = read_bytes(path, what);
  const std::string name = std::string(what) + " " + path;
  auto truncated = [&](size_t expected) {
    return Error(name + ": truncated: expected " + std::to_string(expected) + " bytes, found " +
                 std::to_string(s.size()));
  };
  constexpr size_t kFixed = kMagicLen + 4 + 4;
  if (s.size() < kFixed) throw truncated(kFixed);
  if (s.compare(0, kMagicLen, magic, kMagicLen) != 0)
    throw Error(name + ": bad magic (not a " + what + " of this format)");
  const auto version = get<uint32_t>(s, kMagicLen);
  if (version < kModelFileVersionOldest || version > kModelFileVersion)
    throw Error(name + ": unsupported version " + std::to_string(version) + " (this build reads versions " +
                std::to_string(kModelFileVersionOldest) + " to " + std::to_string(kModelFileVersion) + ")");
  const size_t json_len = get<uint32_t>(s, kMagicLen + 4);
  if (s.size() < kFixed + json_len + 8) throw truncated(kFixed + json_len + 8 + kHashLen);
  const uint64_t n = get<uint64_t>(s, kFixed + json_len);
  if (n > (uint64_t(1) << 32)) throw Error(name + ": implausible payload size " + std::to_string(n) + " floats");
  const size_t expected = kFixed + json_len + 8 + static_cast<size_t>(n) * sizeof(float) + kHashLen;
  if (s.size() < expected) throw truncated(expected);
  if (s.size() > expected)
    throw Error(name + ": " + std::to_string(s.size() - expected) + " trailing bytes after the checksum (expected " +
                std::to_string(expected) + " bytes, found " + std::to_string(s.size()) + ")");
  const Sha256Digest h = sha256(s.data(), expected - kHashLen);
  if (std::memcmp(h.data(), s.data() + expected - kHashLen, kHashLen) != 0)
    throw Error(name + ": checksum mismatch (SHA-256 differs: the file is corrupted or was modified)");
  Container c;
  c.version = version;
  c.json = s.substr(kFixed, json_len);
  c.payload.resize(static_cast<size_t>(n));
  std::memcpy(c.payload.data(), s.data() + kFixed + json_len + 8, static_cast<size_t>(n) * sizeof(float));
  return c;
}

size_t skip_payload_floats(int steps) {
  const auto F = static_cast<size_t>(kSkipFeatures), S = static_cast<size_t>(steps);
  return 2 * F + F * S + S;
}

void append_skip(const LinearSkip& skip, std::vector<float>& payload) {
  for (const auto* v : {&skip.feature_mean, &skip.feature_sd, &skip.weights, &skip.intercept})
    payload.insert(payload.end(), v->begin(), v->end());
}

LinearSkip read_skip(const std::vector<float>& payload, size_t at, int steps) {
  const auto F = static_cast<size_t>(kSkipFeatures), S = static_cast<size_t>(steps);
  auto take = [&](size_t k) {
    std::vector<float> v(payload.begin() + static_cast<long>(at), payload.begin() + static_cast<long>(at + k));
    at += k;
    return v;
  };
  LinearSkip k;
  k.feature_mean = take(F);
  k.feature_sd = take(F);
  k.weights = take(F * S);
  k.intercept = take(S);
  return k;
}

void save_model(const LstmModel& m, const std::string& path) {
  m.validate("save_model " + path);
  nlohmann::json j;
  j["format"] = kModelFormat;
  j["architecture"] = {{"inputs", m.arch.inputs}, {"layers", m.arch.layers}, {"units", m.arch.units},
                       {"outputs", m.arch.outputs}, {"steps", m.arch.steps}};
  j["parameter_order"] =
      "per layer: W_x (4H x n_in, row-major), W_h (4H x H, row-major), b (4H); gates i,f,g,o; then W_y, b_y";
  j["features"] = model_features();
  j["output"] = kModelOutput;
  j["normalisation"] = {{"in_mean", m.in_mean}, {"in_sd", m.in_sd}, {"out_mean", m.out_mean}, {"out_sd", m.out_sd}};
  j["speed_range_mps"] = {m.speed_min_mps, m.speed_max_mps};
  j["provenance"] = nlohmann::json::parse(m.provenance_json);
  std::vector<float> payload = m.params;
  if (m.skip.present()) {
    j["linear_skip"] = {
        {"features", {"leg_ratio", "speed_mps", "speed_mps^2", "hip_flexion_deg at points 0,10,..,90",
                      "knee_flexion_deg at points 0,10,..,90"}},
        {"feature_count", kSkipFeatures},
        {"floats", skip_payload_floats(m.arch.steps)},
        {"payload_order", "after the LSTM parameters: feature_mean, feature_sd, weights (features x steps, "
                          "row-major), intercept (steps)"},
        {"output", "added to out_mean + out_sd * y_n"}};
    append_skip(m.skip, payload);
  }
  write_container(path, kModelMagic, j.dump(1), payload, m.skip.present() ? 2 : 1);
}

LstmModel load_model(const std::string& path, int required_inputs) {
  Container c = read_container(path, kModelMagic, "model file");
  const std::string name = "model file " + path;
  LstmModel m;
  bool has_skip = false;
  try {
    const auto j = nlohmann::json::parse(c.json);
    has_skip = j.contains("linear_skip");
    const auto& a = j.at("architecture");
    m.arch.inputs = a.at("inputs").get<int>();
    m.arch.layers = a.at("layers").get<int>();
    m.arch.units = a.at("units").get<int>();
    m.arch.outputs = a.at("outputs").get<int>();
    m.arch.steps = a.at("steps").get<int>();
    const auto& nz = j.at("normalisation");
    m.in_mean = nz.at("in_mean").get<std::vector<float>>();
    m.in_sd = nz.at("in_sd").get<std::vector<float>>();
    m.out_mean = nz.at("out_mean").get<std::vector<float>>();
    m.out_sd = nz.at("out_sd").get<std::vector<float>>();
    m.speed_min_mps = j.at("speed_range_mps").at(0).get<float>();
    m.speed_max_mps = j.at("speed_range_mps").at(1).get<float>();
    m.provenance_json = j.at("provenance").dump();
    // What the engine feeds and reads, in its order: a file that says
    // otherwise was written for something else (or edited, and re-summed).
    auto require = [&](const char* key, const nlohmann::json& want) {
      if (j.at(key) != want)
        throw Error(name + ": " + key + " " + j.at(key).dump() + ", this build needs " + want.dump());
    };
    require("format", kModelFormat);
    require("output", kModelOutput);
    require("features", model_features());
  } catch (const nlohmann::json::exception& e) {
    throw Error(name + ": bad header: " + e.what());
  }
  validate_architecture(m.arch);
  if (!(std::isfinite(m.speed_min_mps) && std::isfinite(m.speed_max_mps) && m.speed_min_mps >= 0 &&
        m.speed_min_mps <= m.speed_max_mps && m.speed_max_mps <= 10))
    throw Error(name + ": speed_range_mps [" + std::to_string(m.speed_min_mps) + ", " + std::to_string(m.speed_max_mps) +
                "] is not a range of walking speeds (0 <= min <= max <= 10)");
  if (required_inputs > 0 && m.arch.inputs != required_inputs)
    throw Error(name + ": model has " + std::to_string(m.arch.inputs) + " inputs, " +
                std::to_string(required_inputs) + " are needed");
  if (has_skip && c.version < 2)
    throw Error(name + ": version " + std::to_string(c.version) + " file declares a linear skip path (needs version 2)");
  const size_t n_params = param_layout(m.arch).total;
  if (has_skip) {
    const size_t need = n_params + skip_payload_floats(m.arch.steps);
    if (c.payload.size() != need)
      throw Error(name + ": payload has " + std::to_string(c.payload.size()) + " floats, the architecture and its " +
                  "linear skip path need " + std::to_string(need));
    m.skip = read_skip(c.payload, n_params, m.arch.steps);
    c.payload.resize(n_params);
  }
  m.params = std::move(c.payload);
  m.validate(name);
  return m;
}

}  // namespace bws::estimation
