// The three products of the API table agree: the committed LuaLS meta file and
// reference doc equal the generator's output byte for byte, and a live
// protocol's `bws` table holds exactly the described functions (and its
// record tables exactly the described fields).

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "bindings/lua_test_support.hpp"
#include "lua/api.hpp"

namespace bws::test {
namespace {

using lua::ProtocolRunner;

std::string source_file(const std::string& rel) {
  const char* root = std::getenv("BWS_SOURCE_DIR");
  if (root == nullptr) throw std::runtime_error("BWS_SOURCE_DIR is not set (ctest sets it)");
  std::ifstream in(std::string(root) + "/" + rel, std::ios::binary);
  if (!in) throw std::runtime_error(std::string(root) + "/" + rel + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(LuaApi, CommittedMetaFileEqualsGeneratorOutput) {
  EXPECT_EQ(source_file("bindings/lua/bws.meta.lua"), lua::render_meta())
      << "regenerate: bws_lua_gen --meta bindings/lua/bws.meta.lua --doc docs/lua-api.md";
}

TEST(LuaApi, CommittedDocEqualsGeneratorOutput) {
  EXPECT_EQ(source_file("docs/lua-api.md"), lua::render_doc())
      << "regenerate: bws_lua_gen --meta bindings/lua/bws.meta.lua --doc docs/lua-api.md";
}

TEST(LuaApi, EveryFunctionIsDocumentedInMetaAndDoc) {
  const std::string meta = lua::render_meta(), doc = lua::render_doc();
  for (const lua::ApiFunction& fn : lua::api_functions()) {
    EXPECT_NE(meta.find("function " + fn.full_name + "("), std::string::npos) << fn.full_name;
    EXPECT_NE(doc.find("### `" + fn.full_name + "("), std::string::npos) << fn.full_name;
  }
}

// Runs a protocol that prints (to host.log) what it sees.
std::vector<std::string> live_lines(const std::string& script) {
  TempDir dir{"bws-lua-api"};
  FakeHost host;
  ProtocolRunner runner(host);
  runner.start(write_file(dir.path() / "walk.lua", script));
  EXPECT_EQ(run_steps(runner, host), ProtocolRunner::Status::Finished) << runner.error();
  return host.logs;
}

TEST(LuaApi, LiveBwsTableHoldsExactlyTheDescribedFunctions) {
  const auto names = live_lines(
      "local function walk(t, prefix)\n"
      "  for k, v in pairs(t) do\n"
      "    if type(v) == 'table' then walk(v, prefix .. k .. '.')\n"
      "    else print(prefix .. k .. ' ' .. type(v)) end\n"
      "  end\n"
      "end\n"
      "walk(bws, 'bws.')\n");
  std::vector<std::string> expected;
  for (const lua::ApiFunction& fn : lua::api_functions()) expected.push_back(fn.full_name + " function");
  std::vector<std::string> got = names;
  std::sort(got.begin(), got.end());
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(got, expected);
  EXPECT_EQ(lua::api_functions().size(), 32u);  // + bws.lift.gains, bws.lift.set_gains (the console)
}

// The tables functions return carry exactly their described fields.
TEST(LuaApi, RecordTablesHoldExactlyTheDescribedFields) {
  const auto lines = live_lines(
      "local function keys(name, t)\n"
      "  local k = {}\n"
      "  for key in pairs(t) do k[#k + 1] = key end\n"
      "  table.sort(k)\n"
      "  print(name .. ' ' .. table.concat(k, ','))\n"
      "end\n"
      "keys('bws.SessionInfo', bws.session.info())\n"
      "keys('bws.SubjectInfo', bws.subject.info())\n"
      "keys('bws.ImuStatus', bws.imu.status('pelvis'))\n"
      "keys('bws.JointAngles', bws.kinematics.angles())\n"
      "keys('bws.PredictionInfo', bws.estimator.prediction())\n"
      "keys('bws.LiftStatus', bws.lift.status())\n");
  ASSERT_EQ(lines.size(), 6u);
  for (const std::string& line : lines) {
    const std::string type = line.substr(0, line.find(' '));
    std::vector<std::string> fields;
    for (const lua::ApiParam& f : lua::api_type(type).fields) fields.push_back(f.name);
    std::sort(fields.begin(), fields.end());
    std::string joined;
    for (const std::string& f : fields) joined += (joined.empty() ? "" : ",") + f;
    EXPECT_EQ(line, type + " " + joined);
  }
}

TEST(LuaApi, CycleEventTableHoldsTheDescribedFields) {
  TempDir dir{"bws-lua-api"};
  FakeHost host;
  ProtocolRunner runner(host);
  runner.start(write_file(dir.path() / "ev.lua",
                          "bws.on_cycle(function(ev)\n"
                          "  local k = {}\n"
                          "  for key in pairs(ev) do k[#k + 1] = key end\n"
                          "  table.sort(k)\n"
                          "  print(table.concat(k, ','))\n"
                          "end)\n"
                          "bws.wait.seconds(10)\n"));
  runner.step(0.0);
  lua::CycleEvent ev;
  ev.stance_symmetry_pct = 1.0;
  runner.deliver_cycle(ev);
  std::vector<std::string> fields;
  for (const lua::ApiParam& f : lua::api_type("bws.CycleEvent").fields) fields.push_back(f.name);
  std::sort(fields.begin(), fields.end());
  std::string joined;
  for (const std::string& f : fields) joined += (joined.empty() ? "" : ",") + f;
  EXPECT_THAT(host.logs, ::testing::ElementsAre(joined));
  EXPECT_THROW(lua::api_type("bws.Nope"), Error);
}

}  // namespace
}  // namespace bws::test
