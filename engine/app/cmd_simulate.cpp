// bws simulate: a virtual subject walking through the kinematics pipeline.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/console_option.hpp"
#include "app/real_time_option.hpp"
#include "core/clock.hpp"
#include "kinematics/mounting_file.hpp"
#include "core/device_config.hpp"
#include "core/error.hpp"
#include "hardware/can/bus_spec.hpp"
#include "hardware/sim/sim_rig.hpp"
#include "hardware/simcan/can_rig.hpp"
#include "hardware/simcan/udp_rig.hpp"
#include "session/console/console_driver.hpp"
#include "session/lift/gains_file.hpp"
#include "session/simulation/simulate.hpp"
#include "session/supervisor/shutdown.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>

namespace bws::app {
namespace {

void print_lift_summary(const nlohmann::json& j) {
  auto num = [&](const char* key) { return j[key].is_number() ? j[key].get<double>() : std::nan(""); };
  std::printf("lift: %s, r %.2f, beta %.2f; safety state at the end: %s\n", j["strategy"].get<std::string>().c_str(),
              num("support_ratio"), num("beta"), j["final_safety_state"].get<std::string>().c_str());
  if (j["vcha_lift_error_rms_mm"].is_number())
    std::printf("VCHA lift error vs commanded trajectory: %.2f mm RMS (max %.2f mm)\n", num("vcha_lift_error_rms_mm"),
                num("vcha_lift_error_max_mm"));
  if (j["true_force_error_rms_pct_bw"].is_number())
    std::printf("constant-BWS force error: %.2f %% of body weight RMS\n", num("true_force_error_rms_pct_bw"));
  if (j.contains("lift_drop_after_fault_mm"))
    std::printf("after the first fault: lift fell at most %.2f mm below its pre-fault gait trough (%.2f mm below its "
                "position at the fault), harness force at least %.1f N\n",
                num("lift_drop_after_fault_mm"), num("lift_drop_below_fault_position_mm"), num("min_force_after_fault_n"));
}

}  // namespace

int cmd_simulate(const std::vector<std::string>& argv) {
  const auto e = subject::ImuErrorModel::measurement_default();
  const Args args("simulate",
                  "Runs the virtual walker and its five simulated IMUs (waist, thighs, shanks) through\n"
                  "standing calibration, joint angles and gait segmentation, and writes a session folder\n"
                  "DIR/<session-id>/ with events.lcmlog, manifest.json and csv/<CHANNEL>.csv.\n"
                  "The same seed gives byte-identical logs and CSV. The last line printed is the folder.",
                  {
                      {"speed", "M/S", "treadmill speed, 0.4 .. 1.8", "1.0"},
                      {"profile", "NAME", "healthy | hemiplegic", "healthy"},
                      {"severity", "LEVEL", "hemiplegic paretic-leg Lovett grade: III | IV (III more impaired)", "IV"},
                      {"paretic-side", "SIDE", "r | l", "r"},
                      {"height", "M", "body height", "1.70"},
                      {"leg-ratio", "R", "leg length (standing hip height) / body height", "0.53"},
                      {"mass", "KG", "body mass", "70"},
                      {"variability", "X", "scale of cycle-to-cycle variability (0 = identical cycles)", "1"},
                      {"stand", "S", "quiet standing at the start, used for calibration", "3"},
                      {"duration", "S", "session length, standing included", "60"},
                      {"seed", "N", "seed of every random draw", "1"},
                      {"imu-noise", "DEG", "IMU white noise, RMS total angle", std::to_string(e.white_noise_deg_rms).substr(0, 3)},
                      {"imu-misalignment", "DEG", "fixed mounting error per sensor", std::to_string(e.misalignment_deg).substr(0, 3)},
                      {"imu-drift", "DEG/MIN", "orientation drift per sensor", std::to_string(e.drift_deg_per_min).substr(0, 3)},
                      {"imu-dropout", "P", "probability a sensor sample is dropped", "0"},
                      {"imu-jitter", "MS", "device timestamp jitter (sd)", "0"},
                      {"mounting", "FILE.json", "nominal sensor mounting (default: the paper layout, "
                                                "hardware/devices/imu_mounting_paper.json)", ""},
                      {"model", "PATH", "CoM-height LSTM for the estimation hop (BWS_COM_PREDICTION)", BWS_DEFAULT_MODEL},
                      {"no-estimation", "", "run without the LSTM", ""},
                      {"imu-csv", "PATH", "also write the IMU stream as the CSV `bws kinematics` reads", ""},
                      {"out", "DIR", "where session folders go", "./sessions"},
                      {"realtime", "", "pace the session on the wall clock instead of as fast as possible", ""},
                      {"rt-priority", "N", "with --realtime: run the control thread SCHED_FIFO at N (1-98) with "
                                           "memory locked; 0 keeps the scheduling it was started with", "0"},
                      {"lift", "STRATEGY", "run the lift and the simulated plant at the device's control rate: "
                                           "constant (constant BWS at --support-ratio) | vcha | blend (--beta)", ""},
                      {"support-ratio", "R", "share of body weight constant BWS holds", "0.2"},
                      {"beta", "B", "blend: 0 = constant BWS, 1 = VCHA", "0.5"},
                      {"height-offset", "M", "VCHA lift trajectory offset", "0"},
                      {"gains", "GAINS.json", "controller gains from `bws identify` (default: designed for 10 kN/m)", ""},
                      {"device", "FILE.json", "device config (limits, watchdogs); default: the reference lift, "
                                              "hardware/devices/reference_lift.json", ""},
                      {"drive", "KIND", "the lift's world: sim (devices straight on the plant) | virtual (the CANopen "
                                        "drivers over an in-process CAN bus) | udp:BASE[:SLOT] (the drivers over the UDP "
                                        "bridge against `bws sim-drive`, docs/sim-drive.md)", "sim"},
                      {"fault", "NAME@S[,...]", "inject faults at session times, e.g. load_cell_stuck@20,"
                                                "lift_drive_fault@30 (`--fault list` names them)", ""},
                      {"live-lcm", "URL", "also publish every message live, e.g. udpm://239.255.76.67:7667?ttl=0", ""},
                      {"console", "PATH", "take commands from `bws console` on this owner-only socket (the session's "
                                          "only driver); a bare --console means SESSION_DIR/console.sock", ""},
                  },
                  {}, with_console_option(argv));
  if (args.print_help_if_requested()) return 0;
  session::SimulateOptions o;
  auto& w = o.walker;
  w.speed_mps = args.number_in("speed", 0.4, 1.8);
  const std::string profile = args.str("profile");
  if (profile == "healthy") w.profile = subject::Profile::Healthy;
  else if (profile == "hemiplegic") w.profile = subject::Profile::Hemiplegic;
  else throw UsageError("simulate: --profile must be healthy or hemiplegic, got '" + profile + "'");
  const std::string severity = args.str("severity");
  if (severity == "III") w.severity = subject::Lovett::III;
  else if (severity == "IV") w.severity = subject::Lovett::IV;
  else throw UsageError("simulate: --severity must be III or IV, got '" + severity + "'");
  const std::string side = args.str("paretic-side");
  if (side == "r") w.paretic_side = Side::Right;
  else if (side == "l") w.paretic_side = Side::Left;
  else throw UsageError("simulate: --paretic-side must be r or l, got '" + side + "'");
  w.body.height_m = args.number("height");
  w.body.leg_ratio = args.number("leg-ratio");
  w.body.mass_kg = args.number("mass");
  w.variability = args.number("variability");
  w.stand_s = args.number("stand");
  o.duration_s = args.number_in("duration", 0.0, 7 * 24 * 3600.0);
  const long seed = args.integer("seed");
  if (seed < 0) throw UsageError("simulate: --seed must be >= 0, got " + args.str("seed"));
  o.seed = static_cast<uint64_t>(seed);
  o.imu.white_noise_deg_rms = args.number("imu-noise");
  o.imu.misalignment_deg = args.number("imu-misalignment");
  o.imu.drift_deg_per_min = args.number("imu-drift");
  o.imu.dropout_prob = args.number("imu-dropout");
  o.imu.timestamp_jitter_ms = args.number("imu-jitter");
  o.imu_csv = args.str("imu-csv");
  if (args.has("mounting")) o.mounting = kinematics::read_mounting_file(args.str("mounting"));
  o.out_dir = args.str("out");
  o.realtime = args.flag("realtime");
  const int rt_priority = real_time_priority(args, o.realtime, 0, "--realtime");
  if (!args.flag("no-estimation")) {
    o.model_path = args.str("model");
    // The shipped default model may be absent in a tree that has not trained
    // one; a model asked for explicitly must exist.
    if (!args.has("model") && !std::ifstream(o.model_path)) {
      std::fprintf(stderr, "bws simulate: no model at %s; running without estimation\n", o.model_path.c_str());
      o.model_path.clear();
    }
  }

  o.live_lcm_url = args.str("live-lcm");
  if (args.has("lift")) {
    session::LiftSessionOptions lift;
    try {
      lift.strategy = session::parse_strategy(args.str("lift"));
    } catch (const Error& err) {
      throw UsageError(std::string("simulate: --lift: ") + err.what());
    }
    lift.support_ratio = args.number_in("support-ratio", 0.0, 1.0);
    lift.beta = args.number_in("beta", 0.0, 1.0);
    lift.height_offset_m = args.number_in("height-offset", -0.2, 0.2);
    if (args.has("device")) lift.device = load_device_config(args.str("device"));
    if (args.has("gains")) lift.gains = session::read_gains_file(args.str("gains"));
    const std::string drive = args.str("drive");
    if (drive == "sim") {
      lift.make_plant = sim::make_sim_rig;
    } else if (drive == "virtual") {
      lift.make_plant = simcan::make_can_rig;
    } else if (drive.rfind("udp:", 0) == 0) {
      try {
        lift.make_plant = simcan::udp_rig_factory(can::parse_bus_spec(drive));
      } catch (const Error& err) {
        throw UsageError(std::string("simulate: --drive: ") + err.what());
      }
    } else {
      throw UsageError("simulate: --drive must be sim, virtual or udp:BASE[:SLOT], got '" + drive + "'");
    }
    if (args.has("fault")) {
      std::string list = args.str("fault");
      if (list == "list") {
        session::PlantSetup probe;
        std::printf("session faults: imu_dropout prediction_missing script_error operator_pause operator_stop\nplant faults:");
        const auto names = drive == "sim" ? sim::make_sim_rig(probe)->fault_names() : simcan::can_rig_fault_names();
        for (const auto& n : names) std::printf(" %s", n.c_str());
        std::printf("\n");
        return 0;
      }
      size_t start = 0;
      while (start <= list.size()) {
        const size_t comma = list.find(',', start);
        const std::string item = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        try {
          lift.faults.push_back(session::parse_scheduled_fault(item));
        } catch (const Error& err) {
          throw UsageError(std::string("simulate: --fault: ") + err.what());
        }
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    }
    if (lift.strategy != session::Strategy::ConstantBws && o.model_path.empty())
      throw UsageError(std::string("simulate: --lift ") + session::strategy_name(lift.strategy) +
                       " follows the CoM prediction and needs a model (--model)");
    o.lift = lift;
  } else {
    for (const char* name : {"fault", "device", "drive"})
      if (args.has(name)) throw UsageError(std::string("simulate: --") + name + " needs --lift");
  }
  supervisor::install_shutdown_handlers();  // SIGINT/SIGTERM: hold, then end the session cleanly

  // The console as the session's only driver (it never ends the session: --duration does).
  std::unique_ptr<console::ConsoleDriver> con;
  if (args.has("console")) {
    console::ConsoleOptions co;
    co.socket_path = args.str("console");
    co.subject.pseudonym = "SIM";
    co.subject.height_m = w.body.height_m;
    co.subject.leg_length_m = w.body.height_m * w.body.leg_ratio;
    co.subject.mass_kg = w.body.mass_kg;
    co.subject.paretic_side = w.profile == subject::Profile::Healthy ? "none"
                              : w.paretic_side == Side::Right      ? "right"
                                                                   : "left";
    co.subject.lovett = w.profile == subject::Profile::Healthy ? "" : w.severity == subject::Lovett::III ? "III" : "IV";
    co.on_listening = [](const std::string& path) {
      std::printf("console: %s (bws console %s)\n", path.c_str(), path.c_str());
      std::fflush(stdout);
    };
    if (!o.realtime)
      std::fprintf(stderr, "bws simulate: warning: --console without --realtime: the session runs faster than the "
                           "wall clock, and the console's heartbeat is watched in session time (docs/console.md)\n");
    co.own_thread = o.realtime;  // a real-time loop never waits for a command
    con = std::make_unique<console::ConsoleDriver>(co);
    o.driver = con.get();
  }

  // Before the session's threads start: they inherit it.
  const std::string scheduling = enter_session_scheduling("simulate", rt_priority, o.realtime);
  if (!scheduling.empty()) o.manifest_extra["scheduling"] = scheduling;  // null becomes an object
  SimClock sim_clock;
  SteadyClock wall_clock;
  Clock& clock = o.realtime ? static_cast<Clock&>(wall_clock) : static_cast<Clock&>(sim_clock);
  const session::SimulateSummary s = session::run_simulation(o, clock, std::time(nullptr));

  for (const auto& warning : s.warnings) std::fprintf(stderr, "bws simulate: warning: %s\n", warning.c_str());
  std::printf("cycles detected: right %d, left %d (walker: %d, %d hip peaks)\n", s.cycles[0], s.cycles[1],
              s.true_cycles[0], s.true_cycles[1]);
  std::printf("flexion RMSE vs truth: hip %.2f deg, knee %.2f deg\n", s.hip_flexion_rmse_deg, s.knee_flexion_rmse_deg);
  if (s.predictions > 0)
    std::printf("CoM predictions: %d cycles, RMSE vs truth %.2f mm (max %.2f mm), hand-over median %.2f ms, max %.2f ms\n",
                s.predictions, s.prediction_rmse_mm, s.prediction_max_error_mm, s.handoff_median_ms, s.handoff_max_ms);
  if (o.realtime) std::printf("real-time overruns: %llu\n", static_cast<unsigned long long>(s.overruns));
  if (!s.lift.is_null()) print_lift_summary(s.lift);
  if (s.outcome == "interrupted") std::printf("interrupted: the lift held, the session ended cleanly\n");
  if (!o.imu_csv.empty()) std::printf("IMU CSV: %s\n", o.imu_csv.c_str());
  // An absolute path, so the last line can be pasted from any directory.
  std::printf("%s\n", std::filesystem::absolute(s.session_dir).lexically_normal().c_str());
  return 0;
}

}  // namespace bws::app
