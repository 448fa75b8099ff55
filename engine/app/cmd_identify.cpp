// bws identify: the harness/lift model from step and sine-sweep responses,
// with Ceres, and the controller gains designed from it (a gains file that
// `bws simulate --gains` reads).
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"
#include "datasets/csv_table.hpp"
#include "hardware/sim/identification_experiment.hpp"
#include "identification/identify.hpp"
#include "session/lift/gains_file.hpp"

#include <cstdio>
#include <filesystem>

namespace bws::app {
namespace {

// A recorded response: t_s, commanded_position_m, commanded_velocity_mps,
// measured_position_m, measured_force_n [, pelvis_height_m].
identification::ResponseRecord read_record(const std::string& path) {
  const datasets::CsvTable t = datasets::read_csv(path);
  identification::ResponseRecord r;
  r.name = path;
  r.t_s = t.numbers("t_s");
  r.commanded_position_m = t.numbers("commanded_position_m");
  r.commanded_velocity_mps = t.numbers("commanded_velocity_mps");
  r.measured_position_m = t.numbers("measured_position_m");
  r.measured_force_n = t.numbers("measured_force_n");
  if (t.has_column("pelvis_height_m")) r.pelvis_height_m = t.numbers("pelvis_height_m");
  identification::validate(r);
  return r;
}

}  // namespace

int cmd_identify(const std::vector<std::string>& argv) {
  const Args args("identify",
                  "Identifies the harness (stiffness, damping) and the lift (delay, servo bandwidth) from step\n"
                  "and sine-sweep responses with Ceres, designs the controller gains for the identified\n"
                  "harness (docs/identification.md, docs/motion.md) and writes them as a gains file.\n"
                  "Records are CSV with t_s, commanded_position_m, commanded_velocity_mps,\n"
                  "measured_position_m, measured_force_n and optionally pelvis_height_m, at a uniform rate.",
                  {
                      {"record", "FILE[,FILE]", "recorded responses (a step and a sweep)", ""},
                      {"sim", "", "run the step and sweep on the simulated reference plant instead", ""},
                      {"seed", "N", "load-cell noise seed of the simulated plant", "1"},
                      {"out", "GAINS.json", "where the gains file goes", "gains.json"},
                  },
                  {}, argv);
  if (args.print_help_if_requested()) return 0;
  if (args.flag("sim") == args.has("record")) throw UsageError("identify: give either --record FILE[,FILE] or --sim");
  std::vector<identification::ResponseRecord> records;
  std::string source;
  if (args.flag("sim")) {
    sim::Experiment e;
    const long seed = args.integer("seed");
    if (seed < 0) throw UsageError("identify: --seed must be >= 0, got " + args.str("seed"));
    e.plant.seed = static_cast<uint64_t>(seed);
    records = {sim::run_step(e), sim::run_sweep(e)};
    source = "simulated reference plant (hardware/sim), step + sine sweep, seed " + std::to_string(seed);
  } else {
    const std::string list = args.str("record");
    size_t start = 0;
    for (;;) {
      const size_t comma = list.find(',', start);
      records.push_back(read_record(list.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    source = "records " + list;
  }
  const identification::IdentifiedPlant plant = identification::identify(records);
  const motion::ControllerGains gains = session::gains_for(plant);
  const std::string out = args.str("out");
  session::write_gains_file(out, plant, gains, source);
  std::printf("harness: k %.1f N/m, c %.1f N s/m (rms residual %.2f N over %d taut samples)\n",
              plant.harness.stiffness_n_per_m, plant.harness.damping_n_per_mps, plant.harness_rms_residual_n,
              plant.harness_samples);
  std::printf("lift: delay %.2f ms, servo %.2f Hz, damping %.3f (rms residual %.2f um)\n", plant.lift.delay_s * 1e3,
              plant.lift.bandwidth_hz, plant.lift.damping, plant.lift_rms_residual_m * 1e6);
  std::printf("controller: admittance M %.3f kg, D %.1f N s/m for k %.1f N/m\n", gains.admittance_mass_kg,
              gains.admittance_damping_nspm, gains.harness_stiffness_npm);
  std::printf("%s\n", std::filesystem::absolute(out).lexically_normal().c_str());
  return 0;
}

}  // namespace bws::app
