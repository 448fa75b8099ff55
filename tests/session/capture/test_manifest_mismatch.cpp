// A manifest that does not match its log (issue 6, Bad input): `bws sessions
// verify` on a real session whose manifest.json was edited, one field at a
// time, must fail naming the mismatch exactly. Complements
// tests/integration/test_sessions_cli.cpp (log damage, an edited per-channel
// count, CSV rows and files, the protocol hash), which is not repeated here.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "integration/cli_runner.hpp"

namespace {

using bws_cli::fs::path;
using bws_cli::run;
using bws_cli::slurp;
using ::testing::HasSubstr;
using nlohmann::json;

class ManifestMismatch : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new path(bws_cli::fresh_dir("manifest_mismatch"));
    const auto r = run("simulate --duration 5 --seed 3 --out " + (*root_ / "src").string());
    ASSERT_EQ(r.code, 0) << r.err;
    source_ = new path(bws_cli::last_line(r.out));
  }
  static void TearDownTestSuite() {
    bws_cli::fs::remove_all(*root_);
    delete source_;
    delete root_;
  }
  // A fresh copy of the session whose manifest `edit` changes; returns its folder.
  template <class Edit>
  path copy_with(const std::string& name, Edit&& edit) {
    const path s = *root_ / name / source_->filename();
    bws_cli::fs::remove_all(s.parent_path());
    bws_cli::fs::create_directories(s.parent_path());
    bws_cli::fs::copy(*source_, s, bws_cli::fs::copy_options::recursive);
    json m = original();
    edit(m);
    write(s / "manifest.json", m.dump(2) + "\n");
    return s;
  }
  static json original() { return json::parse(slurp(*source_ / "manifest.json")); }
  static void write(const path& p, const std::string& text) {
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f << text;
  }
  // verify must fail with exactly `lines` (each prefixed with the folder).
  static void expect_fails_with(const path& s, const std::vector<std::string>& lines) {
    const auto r = run("sessions verify " + s.string());
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    std::string expected;
    for (const auto& l : lines) expected += s.string() + ": " + l + "\n";
    EXPECT_EQ(r.out, expected);
    EXPECT_THAT(r.err, HasSubstr("bws sessions verify: 1 of 1 sessions failed"));
  }
  static path* root_;
  static path* source_;
};
path* ManifestMismatch::root_ = nullptr;
path* ManifestMismatch::source_ = nullptr;

TEST_F(ManifestMismatch, TheUneditedCopyVerifies) {
  const path s = copy_with("intact", [](json&) {});
  const auto r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": ok ("));
}

TEST_F(ManifestMismatch, ChannelTypeDiffersFromTheLogsType) {
  const path s = copy_with("type", [](json& m) { m["channels"]["BWS_JOINTS"]["type"] = "imu_sample_t"; });
  expect_fails_with(s, {"manifest says BWS_JOINTS carries 'imu_sample_t', bws channels carry joint_angles_t"});
}

TEST_F(ManifestMismatch, ChannelInTheLogButNotInTheManifest) {
  const int64_t n = original()["channels"]["BWS_TRUTH"]["events"].get<int64_t>();
  ASSERT_GT(n, 0);
  const path s = copy_with("missing", [](json& m) { m["channels"].erase("BWS_TRUTH"); });
  expect_fails_with(s, {"the log has " + std::to_string(n) + " events on BWS_TRUTH, the manifest lists none"});
}

TEST_F(ManifestMismatch, ChannelInTheManifestThatBwsDoesNotKnow) {
  const path s = copy_with("unknown", [](json& m) {
    m["channels"]["FOO"] = {{"type", "foo_t"}, {"events", 3}, {"csv", "csv/FOO.csv"}};
  });
  expect_fails_with(s, {"manifest lists channel FOO, which bws does not know"});
}

TEST_F(ManifestMismatch, TotalEventCountDiffers) {
  const int64_t n = original()["events"].get<int64_t>();
  const path s = copy_with("events", [n](json& m) { m["events"] = n + 5; });
  expect_fails_with(s, {"manifest says " + std::to_string(n + 5) + " events, the log has " + std::to_string(n) +
                        " on bws channels"});
}

TEST_F(ManifestMismatch, FirstAndLastTimesDiffer) {
  const json m0 = original();
  const int64_t first = m0["first_utime"].get<int64_t>(), last = m0["last_utime"].get<int64_t>();
  const path s = copy_with("times", [&](json& m) {
    m["first_utime"] = first + 10000;
    m["last_utime"] = last - 10000;
  });
  expect_fails_with(s, {"manifest first_utime " + std::to_string(first + 10000) + " us, the log's first event is at " +
                            std::to_string(first) + " us",
                        "manifest last_utime " + std::to_string(last - 10000) + " us, the log's last event is at " +
                            std::to_string(last) + " us"});
}

TEST_F(ManifestMismatch, FormatIsNotBwsSession1) {
  const path s = copy_with("format", [](json& m) { m["format"] = "bws-session/2"; });
  expect_fails_with(s, {"manifest format is 'bws-session/2', expected bws-session/1"});
}

TEST_F(ManifestMismatch, ModelHashDiffersFromTheModelFile) {
  const json m0 = original();
  const std::string id = m0["model"]["id"].get<std::string>(), model = m0["model"]["path"].get<std::string>();
  const auto at = id.rfind("@sha256:");
  ASSERT_NE(at, std::string::npos) << id;
  const std::string zeros(64, '0');
  const path s = copy_with("model", [&](json& m) { m["model"]["id"] = id.substr(0, at) + "@sha256:" + zeros; });
  expect_fails_with(s, {"model " + model + " has sha256 " + id.substr(at + 8) + ", the manifest records " + zeros});
}

TEST_F(ManifestMismatch, DeviceConfigHashDiffersFromTheConfigFile) {
  const path config = *root_ / "empty_device.json";
  write(config, "");  // sha256 of no bytes is a known constant
  const std::string zeros(64, '0');
  const path s = copy_with("device", [&](json& m) {
    m["device_config"]["source"] = config.string();
    m["device_config_sha256"] = zeros;
  });
  expect_fails_with(s, {"device config " + config.string() +
                        " has sha256 e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855, "
                        "the manifest records " + zeros});
}

TEST_F(ManifestMismatch, TornManifestIsNamedAndTheLogStillChecked) {
  const path s = copy_with("torn", [](json&) {});
  const std::string whole = slurp(s / "manifest.json");
  write(s / "manifest.json", whole.substr(0, whole.size() / 2));  // as a non-atomic writer could leave it
  const auto r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, ::testing::StartsWith(s.string() + ": " + (s / "manifest.json").string() + ": not valid JSON ("));
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "the log itself is intact: " << r.out;
}

TEST_F(ManifestMismatch, MissingManifestIsNamed) {
  const path s = copy_with("nomanifest", [](json&) {});
  bws_cli::fs::remove(s / "manifest.json");
  expect_fails_with(s, {(s / "manifest.json").string() + ": cannot be read"});
}

TEST_F(ManifestMismatch, UnfinishedSessionIsAWarningNotAFailure) {
  const path s = copy_with("running", [](json& m) { m["outcome"] = "running"; });
  const auto r = run("sessions verify " + s.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr(s.string() +
                               ": warning: outcome is 'running': the session never finished, the manifest counts "
                               "are not final\n"));
  EXPECT_THAT(r.out, HasSubstr(s.string() + ": ok ("));
}

}  // namespace
