// Model files: round trip, and each refusal with its exact message.
#include "core/error.hpp"
#include "core/rng.hpp"
#include "estimation/model_file.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iterator>

#include "synthetic.hpp"
#include "core/sha256.hpp"

namespace bws::estimation {
namespace {

LstmModel small_model(int inputs = 4) {
  LstmArchitecture a;
  a.inputs = inputs;
  a.layers = 2;
  a.units = 8;
  LstmModel m = LstmModel::zeros(a);
  Rng r(3);
  m.init_gaussian(r, 0.2f);
  m.in_mean = std::vector<float>(static_cast<size_t>(inputs), 0.5f);
  m.in_sd = std::vector<float>(static_cast<size_t>(inputs), 2.0f);
  m.out_mean = {0.53f};
  m.out_sd = {0.0123456789f};
  m.speed_min_mps = 0.4f;
  m.speed_max_mps = 1.8f;
  m.provenance_json = R"({"seed":3})";
  return m;
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}
void spit(const std::string& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
}
std::string message(const std::string& path, int inputs = 4) {
  try {
    load_model(path, inputs);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ModelFile, RoundTripIsExact) {
  const LstmModel m = small_model();
  const std::string p = test::temp_path("rt.bwsm");
  save_model(m, p);
  const LstmModel r = load_model(p);
  EXPECT_TRUE(r.arch == m.arch);
  EXPECT_EQ(r.params, m.params);  // bit-exact floats
  EXPECT_EQ(r.in_mean, m.in_mean);
  EXPECT_EQ(r.in_sd, m.in_sd);
  EXPECT_EQ(r.out_sd, m.out_sd);
  EXPECT_EQ(r.speed_min_mps, 0.4f);
  EXPECT_EQ(r.speed_max_mps, 1.8f);
  EXPECT_EQ(r.provenance_json, R"({"seed":3})");
  // Same model, same bytes.
  const std::string p2 = test::temp_path("rt2.bwsm");
  save_model(r, p2);
  EXPECT_EQ(slurp(p), slurp(p2));
  EXPECT_EQ(file_sha256_hex(p), file_sha256_hex(p2));
  EXPECT_EQ(file_sha256_hex(p).size(), 64u);
}

TEST(ModelFile, Refusals) {
  const LstmModel m = small_model();
  const std::string p = test::temp_path("bad.bwsm");
  save_model(m, p);
  const std::string good = slurp(p);
  const size_t n = good.size();

  EXPECT_EQ(message(test::temp_path("does_not_exist.bwsm")),
            "model file " + test::temp_path("does_not_exist.bwsm") + ": cannot open (No such file or directory)");

  spit(p, good.substr(0, n - 10));
  EXPECT_EQ(message(p), "model file " + p + ": truncated: expected " + std::to_string(n) + " bytes, found " +
                            std::to_string(n - 10));
  spit(p, good.substr(0, 5));
  EXPECT_EQ(message(p), "model file " + p + ": truncated: expected 16 bytes, found 5");

  std::string s = good;
  s[0] = 'X';
  spit(p, s);
  EXPECT_EQ(message(p), "model file " + p + ": bad magic (not a model file of this format)");

  s = good;
  s[8] = 3;
  spit(p, s);
  EXPECT_EQ(message(p), "model file " + p + ": unsupported version 3 (this build reads versions 1 to 2)");

  s = good;
  s[n - 100] = static_cast<char>(s[n - 100] ^ 0x01);  // one bit of one weight
  spit(p, s);
  EXPECT_EQ(message(p), "model file " + p + ": checksum mismatch (SHA-256 differs: the file is corrupted or was modified)");

  spit(p, good + "x");
  EXPECT_EQ(message(p), "model file " + p + ": 1 trailing bytes after the checksum (expected " + std::to_string(n) +
                            " bytes, found " + std::to_string(n + 1) + ")");

  save_model(small_model(3), p);
  EXPECT_EQ(message(p), "model file " + p + ": model has 3 inputs, 4 are needed");
  EXPECT_NO_THROW(load_model(p, 3));

  // NaN weight: written through the container (save_model refuses it), with
  // a valid checksum, so the NaN check itself is what refuses it.
  LstmModel bad = small_model();
  const ParamLayout lay = param_layout(bad.arch);
  bad.params[lay.layer[1].wh + 5] = std::nanf("");
  EXPECT_THROW(save_model(bad, p), Error);
  save_model(small_model(), p);
  s = slurp(p);
  Container c = read_container(p, kModelMagic, "model file");
  c.payload[lay.layer[1].wh + 5] = std::nanf("");
  write_container(p, kModelMagic, c.json, c.payload);
  EXPECT_EQ(message(p), "model file " + p + ": weight " + std::to_string(lay.layer[1].wh + 5) + " (layer 1 W_h) is nan");
}

// A header edited and re-summed (the checksum is no signature): what the
// engine feeds and reads must still be what the file says, in its order.
TEST(ModelFile, AReSummedHeaderThatDescribesAnotherModelIsRefused) {
  const std::string p = test::temp_path("header.bwsm");
  save_model(small_model(), p);
  const Container good = read_container(p, kModelMagic, "model file");
  auto with = [&](const char* key, const nlohmann::json& value) {
    nlohmann::json j = nlohmann::json::parse(good.json);
    j[key] = value;
    write_container(p, kModelMagic, j.dump(1), good.payload);
    return message(p);
  };
  EXPECT_EQ(with("features", {"knee_flexion_deg", "hip_flexion_deg", "speed_mps", "leg_ratio"}),
            "model file " + p + ": features [\"knee_flexion_deg\",\"hip_flexion_deg\",\"speed_mps\",\"leg_ratio\"], "
            "this build needs [\"leg_ratio\",\"speed_mps\",\"hip_flexion_deg\",\"knee_flexion_deg\"]");
  EXPECT_EQ(with("format", "not-bws"), "model file " + p + ": format \"not-bws\", this build needs \"bws-lstm\"");
  EXPECT_EQ(with("output", "pelvis_tilt"),
            "model file " + p + ": output \"pelvis_tilt\", this build needs \"com_height_over_body_height\"");
  EXPECT_EQ(with("speed_range_mps", {2.0, 1.0}),
            "model file " + p + ": speed_range_mps [2.000000, 1.000000] is not a range of walking speeds "
            "(0 <= min <= max <= 10)");
  EXPECT_EQ(with("speed_range_mps", {0.4, 1e30}).rfind("model file " + p + ": speed_range_mps [0.400000, ", 0), 0u);
  EXPECT_EQ(with("speed_range_mps", {1.0, 1.0}), "(no error)") << "one trained speed is a range";
}

// A model with a linear skip path: version 2, the skip floats after the
// parameters, bit-exact round trip; a model without one stays version 1.
TEST(ModelFile, LinearSkipRoundTripsInVersion2) {
  LstmModel m = small_model();
  const std::string p1 = test::temp_path("v1.bwsm"), p2 = test::temp_path("v2.bwsm");
  save_model(m, p1);
  EXPECT_EQ(slurp(p1)[8], 1);
  m = test::with_skip(m, test::synthetic_dataset(3, 10, 4));
  save_model(m, p2);
  const std::string bytes = slurp(p2);
  EXPECT_EQ(bytes[8], 2);
  const LstmModel r = load_model(p2);
  EXPECT_EQ(r.params, m.params);
  EXPECT_EQ(r.skip.feature_mean, m.skip.feature_mean);
  EXPECT_EQ(r.skip.feature_sd, m.skip.feature_sd);
  EXPECT_EQ(r.skip.weights, m.skip.weights);
  EXPECT_EQ(r.skip.intercept, m.skip.intercept);
  EXPECT_EQ(r.skip.weights.size(), 2300u);  // 23 features x 100 points
  const Container c = read_container(p2, kModelMagic, "model file");
  EXPECT_EQ(c.payload.size(), param_layout(m.arch).total + 23 + 23 + 2300 + 100);
  EXPECT_FALSE(load_model(p1).skip.present());

  // A version-1 container that declares a skip path; a skip block one float short.
  write_container(p2, kModelMagic, c.json, c.payload, 1);
  EXPECT_EQ(message(p2), "model file " + p2 + ": version 1 file declares a linear skip path (needs version 2)");
  std::vector<float> short_payload(c.payload.begin(), c.payload.end() - 1);
  write_container(p2, kModelMagic, c.json, short_payload, 2);
  EXPECT_EQ(message(p2), "model file " + p2 + ": payload has " + std::to_string(short_payload.size()) +
                             " floats, the architecture and its linear skip path need " +
                             std::to_string(c.payload.size()));
  // A non-finite skip weight, with a valid checksum.
  std::vector<float> nan_payload = c.payload;
  nan_payload[param_layout(m.arch).total + 46 + 7] = std::nanf("");
  write_container(p2, kModelMagic, c.json, nan_payload, 2);
  EXPECT_EQ(message(p2), "model file " + p2 + ": linear skip weight 7 is nan");
}

TEST(ModelFile, ParamLayoutIsDocumentedOrder) {
  LstmArchitecture a;  // 2 x 120, 4 inputs
  const ParamLayout p = param_layout(a);
  EXPECT_EQ(p.layer[0].wx, 0u);
  EXPECT_EQ(p.layer[0].wh, 480u * 4);
  EXPECT_EQ(p.layer[0].b, 480u * 4 + 480u * 120);
  EXPECT_EQ(p.layer[1].wx, 480u * 4 + 480u * 120 + 480);
  EXPECT_EQ(p.total, 480u * (4 + 120 + 1) + 480u * (120 + 120 + 1) + 120 + 1);  // 175,801
  EXPECT_EQ(param_block_name(a, p.by), "head b_y");
  EXPECT_EQ(param_block_name(a, p.layer[1].b + 3), "layer 1 b");
}

}  // namespace
}  // namespace bws::estimation
