// The `bws` program driven as a user drives it: exit codes, one-line errors,
// --help on every subcommand, and byte-identical sessions for one seed.
#include "cli_runner.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

using namespace bws_cli;
namespace fs = std::filesystem;

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* c : {"simulate", "kinematics", "dataset", "train", "eval", "estimate", "identify", "can", "sim-drive",
                        "protocol", "run", "check"}) {
    const CliResult r = run(std::string(c) + " --help");
    EXPECT_EQ(r.code, 0) << c;
    EXPECT_NE(r.out.find(std::string("usage: bws ") + c), std::string::npos) << r.out;
  }
  EXPECT_EQ(run("--help").code, 0);
}

TEST(Cli, ErrorsAreOneLineAndNonZero) {
  CliResult r = run("simulate --speed fast");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws simulate: --speed expects a number, got 'fast'\n");
  r = run("simulate --speed 3");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws simulate: --speed must be in [0.4, 1.8], got 3\n");
  r = run("simulate --bogus 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws simulate: unknown option --bogus (see --help)\n");
  r = run("frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "bws: unknown command 'frobnicate' (bws --help lists them)\n");
  r = run("kinematics /nonexistent.sto --out /tmp/x.csv");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent.sto"), std::string::npos) << r.err;
}

TEST(Cli, SimulateWritesASessionAndIsByteIdenticalForOneSeed) {
  const fs::path a = fresh_dir("a"), b = fresh_dir("b");
  const std::string common = "simulate --duration 20 --seed 7 --profile hemiplegic --severity III --speed 0.8 --out ";
  const CliResult ra = run(common + a.string());
  const CliResult rb = run(common + b.string());
  ASSERT_EQ(ra.code, 0) << ra.err;
  ASSERT_EQ(rb.code, 0) << rb.err;
  const fs::path sa = last_line(ra.out), sb = last_line(rb.out);
  ASSERT_TRUE(fs::is_directory(sa)) << ra.out;
  EXPECT_EQ(sa.parent_path(), a);
  ASSERT_TRUE(fs::exists(sa / "events.lcmlog"));
  ASSERT_TRUE(fs::exists(sa / "manifest.json"));
  const std::string log = slurp(sa / "events.lcmlog");
  EXPECT_GT(log.size(), 100000u);
  EXPECT_EQ(log, slurp(sb / "events.lcmlog"));
  int csv_files = 0;
  for (const auto& e : fs::directory_iterator(sa / "csv")) {
    ++csv_files;
    EXPECT_EQ(slurp(e.path()), slurp(sb / "csv" / e.path().filename())) << e.path();
  }
  EXPECT_GE(csv_files, 9);
  // The shipped default model runs the estimation hop without any training first.
  EXPECT_TRUE(fs::exists(sa / "csv" / "BWS_COM_PREDICTION.csv"));
  EXPECT_NE(slurp(sa / "manifest.json").find("default.bwsm@sha256:"), std::string::npos);
  EXPECT_NE(ra.out.find("CoM predictions: "), std::string::npos) << ra.out;
  // A different seed gives a different log.
  const fs::path c = fresh_dir("c");
  const CliResult rc = run("simulate --duration 20 --seed 8 --profile hemiplegic --severity III --speed 0.8 --out " + c.string());
  ASSERT_EQ(rc.code, 0) << rc.err;
  EXPECT_NE(slurp(fs::path(last_line(rc.out)) / "events.lcmlog"), log);
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove_all(c);
}
