// bws dataset: build, convert and inspect CoM-estimation datasets (.bwsds).
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "datasets/cohort.hpp"
#include "datasets/recorded.hpp"
#include "estimation/dataset.hpp"
#include "kinematics/readers.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <map>
#include <sstream>

namespace bws::app {
namespace {

std::vector<double> parse_speeds(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t n = 0;
      v.push_back(std::stod(item, &n));
      if (n != item.size()) throw std::invalid_argument(item);
    } catch (const std::logic_error&) {
      throw UsageError("dataset: --speeds expects comma-separated m/s values, got '" + text + "'");
    }
  }
  if (v.empty()) throw UsageError("dataset: --speeds is empty");
  return v;
}

void print_summary(const estimation::Dataset& d, const std::string& path) {
  std::map<int32_t, size_t> per_subject;
  std::map<long, size_t> per_speed;
  for (const auto& p : d.pairs) {
    ++per_subject[p.subject];
    ++per_speed[std::lround(p.speed_mps * 100)];
  }
  std::printf("%zu cycle pairs, %zu subjects\nper speed:", d.pairs.size(), per_subject.size());
  for (const auto& [s, n] : per_speed) std::printf(" %.2f:%zu", s / 100.0, n);
  std::printf("\n%s\n", path.c_str());
}

int cohort(const std::vector<std::string>& argv) {
  const datasets::CohortOptions defaults;
  const Args args("dataset cohort",
                  "Generates a cohort of virtual subjects (walker -> simulated IMUs -> kinematics pipeline)\n"
                  "and pairs each detected cycle k of the non-paretic leg with the true CoM height over\n"
                  "cycle k+1. Defaults give the paper's training set: 11 subjects x 8 speeds x 75 cycles.",
                  {
                      {"out", "FILE.bwsds", "output dataset (required)", ""},
                      {"healthy", "N", "healthy subjects", "11"},
                      {"lovett-iii", "N", "hemiplegic subjects, Lovett III", "0"},
                      {"lovett-iv", "N", "hemiplegic subjects, Lovett IV", "0"},
                      {"first-id", "N", "id of the first subject (keep ids distinct across datasets)", "0"},
                      {"speeds", "LIST", "comma-separated speeds in m/s", "0.4,0.6,0.8,1.0,1.2,1.4,1.6,1.8"},
                      {"cycles", "N", "cycle pairs per subject and speed", "75"},
                      {"variability", "X", "walker variability scale", "1"},
                      {"true-angles", "", "inputs from the walker's true angles instead of the IMU pipeline", ""},
                      {"seed", "N", "seed", "1"},
                      {"threads", "N", "worker threads", "2"},
                      {"csv", "FILE", "also export one row per pair as CSV", ""},
                  },
                  {}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("out")) throw UsageError("dataset cohort: --out FILE.bwsds is required");
  datasets::CohortOptions o;
  o.healthy = static_cast<int>(args.integer("healthy"));
  o.lovett_iii = static_cast<int>(args.integer("lovett-iii"));
  o.lovett_iv = static_cast<int>(args.integer("lovett-iv"));
  o.first_subject_id = static_cast<int32_t>(args.integer("first-id"));
  o.speeds = parse_speeds(args.str("speeds"));
  o.cycles_per_speed = static_cast<int>(args.integer("cycles"));
  o.variability = args.number("variability");
  o.true_angles = args.flag("true-angles");
  const long seed = args.integer("seed");
  if (seed < 0) throw UsageError("dataset cohort: --seed must be >= 0");
  o.seed = static_cast<uint64_t>(seed);
  o.threads = static_cast<int>(args.integer("threads"));
  o.validate();
  ProgressBar bar("cohort", 8);
  const estimation::Dataset d = datasets::make_cohort(o, [&](int done, int total) { bar.update(done, total); });
  bar.finish();
  estimation::save_dataset(args.str("out"), d);
  if (args.has("csv")) estimation::write_dataset_csv(args.str("csv"), d);
  print_summary(d, args.str("out"));
  return 0;
}

int from_session(const std::vector<std::string>& argv) {
  const Args args("dataset from-session",
                  "Pairs cycles recomputed from a `bws simulate` session (csv/BWS_JOINTS.csv) with its\n"
                  "true CoM height (csv/BWS_TRUTH.csv).",
                  {{"out", "FILE.bwsds", "output dataset (required)", ""},
                   {"subject", "N", "subject id to give the pairs", "0"},
                   {"side", "r|l", "side to use (default: the non-paretic side in the manifest)", ""}},
                  {"SESSION"}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("out")) throw UsageError("dataset from-session: --out FILE.bwsds is required");
  datasets::SessionOptions o;
  o.subject = static_cast<int32_t>(args.integer("subject"));
  if (args.has("side")) {
    const std::string s = args.str("side");
    if (s != "r" && s != "l") throw UsageError("dataset from-session: --side must be r or l, got '" + s + "'");
    o.side = s == "r" ? Side::Right : Side::Left;
  }
  std::vector<std::string> notes;
  const estimation::Dataset d = datasets::dataset_from_session(args.positional(0), o, &notes);
  for (const std::string& note : notes) std::fprintf(stderr, "bws dataset from-session: warning: %s\n", terminal_safe(note).c_str());
  estimation::save_dataset(args.str("out"), d);
  print_summary(d, args.str("out"));
  return 0;
}

int from_kinematics(const std::vector<std::string>& argv) {
  const Args args("dataset from-kinematics",
                  "Pairs the cycles of a `bws kinematics` output CSV (or an OpenSim .mot/.sto of joint angles:\n"
                  "time, hip_flexion_r, knee_angle_r; or a C3D file or Vicon Nexus CSV export with Plug-in Gait's\n"
                  "RHipAngles/RKneeAngles) with a reference CoM / pelvis height (time_s,com_height_m CSV, or the\n"
                  "CentreOfMass Z of a C3D file or Nexus export: the same file will do) on the same clock.",
                  {{"reference", "REF",
                    "time_s,com_height_m CSV, or a .c3d / Nexus export with a CentreOfMass output (required)", ""},
                   {"out", "FILE.bwsds", "output dataset (required)", ""},
                   {"height", "M", "body height (required)", ""},
                   {"leg-length", "M", "standing hip-joint-centre height (required)", ""},
                   {"speed", "M/S", "walking speed (required)", ""},
                   {"side", "r|l", "the non-paretic side", "r"},
                   {"reference-point", "com|hjc|pelvis",
                    "of a C3D or Nexus reference: CentreOfMass (whole body), the mean of LHJC and RHJC (the hip "
                    "joint centres: the mid-hip height the walker and the lift use), or of LASI, RASI, LPSI and RPSI "
                    "(the pelvis markers)",
                    "com"},
                   {"subject", "N", "subject id", "0"}},
                  {"ANGLES"}, argv);
  if (args.print_help_if_requested()) return 0;
  for (const char* r : {"reference", "out", "height", "leg-length", "speed"})
    if (!args.has(r)) throw UsageError(std::string("dataset from-kinematics: --") + r + " is required");
  datasets::RecordedSubject s;
  s.subject = static_cast<int32_t>(args.integer("subject"));
  s.height_m = args.number("height");
  s.leg_length_m = args.number("leg-length");
  s.speed_mps = args.number("speed");
  const std::string side = args.str("side");
  if (side != "r" && side != "l") throw UsageError("dataset from-kinematics: --side must be r or l");
  s.side = side == "r" ? Side::Right : Side::Left;
  const std::string point = args.str("reference-point");
  if (point == "hjc") s.reference_point = datasets::ReferencePoint::HipJointCentres;
  else if (point == "pelvis") s.reference_point = datasets::ReferencePoint::PelvisMarkers;
  else if (point != "com")
    throw UsageError("dataset from-kinematics: --reference-point must be com, hjc or pelvis, got '" + point + "'");
  s.validate();
  std::vector<std::string> notes;
  const estimation::Dataset d = datasets::dataset_from_kinematics_csv(args.positional(0), args.str("reference"), s, &notes);
  for (const std::string& note : notes) std::fprintf(stderr, "bws dataset from-kinematics: %s\n", terminal_safe(note).c_str());
  estimation::save_dataset(args.str("out"), d);
  print_summary(d, args.str("out"));
  return 0;
}

int from_gaittoolbox(const std::vector<std::string>& argv) {
  const Args args("dataset from-gaittoolbox",
                  "Pairs the cycles of a gaittoolbox trial (a folder with vicon/T.csv, e.g. the gaittoolbox S02\n"
                  "sample) with its pelvis height: hip and knee flexion from the Vicon segment orientations,\n"
                  "reference PELV_3. The trial gives no body dimensions: leg length is estimated from the hip\n"
                  "joint centres, height as leg length / 0.530, speed per cycle from the pelvis path\n"
                  "(docs/datasets.md). For `bws adapt` and `bws eval` on that subject.",
                  {{"out", "FILE.bwsds", "output dataset (required)", ""},
                   {"trial", "T", "the trial, when the folder holds several", ""},
                   {"side", "r|l|both", "the side(s) whose cycles are paired", "both"},
                   {"subject", "N", "subject id to give the pairs", "0"}},
                  {"DIR"}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("out")) throw UsageError("dataset from-gaittoolbox: --out FILE.bwsds is required");
  const std::string side = args.str("side");
  if (side != "r" && side != "l" && side != "both")
    throw UsageError("dataset from-gaittoolbox: --side must be r, l or both, got '" + side + "'");
  const kinematics::GaittoolboxTrial trial =
      kinematics::find_gaittoolbox_trial(args.positional(0), args.has("trial") ? args.str("trial") : "");
  estimation::Dataset d;
  nlohmann::json sides = nlohmann::json::array();
  for (Side s : kSides) {
    if (side != "both" && side != std::string(1, side_letter(s))) continue;
    datasets::GaittoolboxInfo info;
    const estimation::Dataset one =
        datasets::dataset_from_gaittoolbox(trial, s, static_cast<int32_t>(args.integer("subject")), &info);
    std::printf("side %c: %d cycles, %zu pairs; leg length %.3f m, height %.3f m (estimated), speed %.2f m/s, "
                "PELV_3 %+.3f m above the hip joint centres\n",
                side_letter(s), info.cycles, one.pairs.size(), info.leg_length_m, info.height_m, info.mean_speed_mps,
                info.pelv_above_hjc_m);
    d.pairs.insert(d.pairs.end(), one.pairs.begin(), one.pairs.end());
    sides.push_back(nlohmann::json::parse(one.header_json));
  }
  d.header_json = sides.size() == 1 ? sides[0].dump() : nlohmann::json{{"sides", sides}}.dump();
  estimation::save_dataset(args.str("out"), d);
  print_summary(d, args.str("out"));
  return 0;
}

int info(const std::vector<std::string>& argv) {
  const Args args("dataset info", "Checks a dataset file and prints its contents and provenance.",
                  {{"csv", "FILE", "also export one row per pair as CSV", ""}}, {"FILE"}, argv);
  if (args.print_help_if_requested()) return 0;
  const estimation::Dataset d = estimation::load_dataset(args.positional(0));
  std::printf("sha256 %s\nheader %s\n", estimation::dataset_hash(args.positional(0)).c_str(), d.header_json.c_str());
  if (args.has("csv")) estimation::write_dataset_csv(args.str("csv"), d);
  print_summary(d, args.positional(0));
  return 0;
}

}  // namespace

int cmd_dataset(const std::vector<std::string>& argv) {
  static const char* kUsage =
      "usage: bws dataset <cohort|from-session|from-kinematics|from-gaittoolbox|info> ...   (each has --help)\n";
  if (argv.empty() || argv[0] == "--help" || argv[0] == "-h") {
    std::fputs(kUsage, argv.empty() ? stderr : stdout);
    return argv.empty() ? 2 : 0;
  }
  const std::vector<std::string> rest(argv.begin() + 1, argv.end());
  if (argv[0] == "cohort") return cohort(rest);
  if (argv[0] == "from-session") return from_session(rest);
  if (argv[0] == "from-kinematics") return from_kinematics(rest);
  if (argv[0] == "from-gaittoolbox") return from_gaittoolbox(rest);
  if (argv[0] == "info") return info(rest);
  throw UsageError("dataset: unknown subcommand '" + argv[0] +
                   "' (cohort, from-session, from-kinematics, from-gaittoolbox, info)");
}

}  // namespace bws::app
