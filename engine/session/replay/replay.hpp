#pragma once
// `bws replay`: the engine driven from a recorded log, deterministically and
// as fast as possible, into a new session folder (DESIGN.md §8).
//
// Inputs : ReplayRequest: the log (a session's events.lcmlog, or a file that
//          lcm-logger wrote), the recorded session's manifest when there is
//          one, or a subject file for a log without one; optionally a model,
//          a protocol driver (--script) and --resimulate.
// What is recomputed: the standing calibration, joint angles, gait events and
//          cycles, CoM predictions and lift commands, from the recorded IMU,
//          insole, belt, load-cell and lift-drive streams (LogSampleSource,
//          RecordedPlant). With resimulate the simulated plant runs again too:
//          it is fed the recorded pelvis path (BWS_TRUTH) and answers the
//          replayed commands, so a changed model or script changes the forces.
// Who steers: the recorded requests (strategy, r, β and belt speed from the
//          recorded BWS_LIFT_CMD and BWS_TREADMILL; phases and capture segments
//          from BWS_PROTOCOL and the manifest), unless a script is given.
// Outputs: the new session (kind "replay"), its manifest naming the source log
//          and its SHA-256, what was replaced, and the replay's own statistics.
// Errors : bws::Error naming the file for a log that cannot be read, a
//          manifest that is not a session manifest, a log without IMU data, a
//          subject missing where nothing else gives the body, a recorded model
//          whose file changed since (hash mismatch), or --resimulate without
//          BWS_TRUTH (nothing to move the simulated pelvis).

#include "core/subject_file.hpp"
#include "session/replay/log_source.hpp"
#include "session/simulation/simulate.hpp"

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <cstdint>
#include <string>
#include <vector>

namespace bws::replay {

struct ReplayRequest {
  std::string log_path;
  nlohmann::json manifest;               // the recorded session's manifest; null: none
  std::string manifest_path;             // where it came from (for messages)
  std::optional<SubjectFile> subject;    // the body when there is no manifest (or to override it)
  std::string model_path;                // "" = the recorded model (hash-checked), or none if none was recorded
  bool no_model = false;                 // replay without estimation even if one was recorded
  bool resimulate = false;
  session::PlantFactory sim_plant;       // the simulated plant for resimulate (hardware/sim, given by the app)
  session::SessionDriver* script = nullptr;  // a protocol driver instead of the recorded requests
  nlohmann::json script_manifest;        // its manifest entry ("protocol")
  std::string out_dir = "sessions";
  bool write_csv = true;                 // false: the new session has no csv/ (--no-csv)
  std::function<void(double fraction, double t_s)> on_progress;  // ~ once per second of session time
};

struct ReplayResult {
  session::SimulateSummary summary;
  LogSourceStats source;
  std::vector<std::string> issues;       // damage found in the source log
  bool lift = false;                     // the replay ran the lift loop
};

// Reads the manifest next to a log (DIR/manifest.json for DIR/events.lcmlog);
// null when there is none. Throws bws::Error for one that is not valid JSON.
nlohmann::json manifest_next_to(const std::string& log_path, std::string* manifest_path);

// The subject the replay will have ({pseudonym, height_m, leg_length_m,
// mass_kg, paretic_side, lovett}), for a script that asks; same errors as run_replay.
nlohmann::json recorded_subject(const ReplayRequest& request);

// The instruction budget the recorded session gave its protocol (manifest
// protocol.instruction_budget, written by `bws run`), so that a replay with
// --script runs it under the same one; `fallback` for a log without it.
// Throws bws::Error naming the manifest for a value that is not a number in
// lo..hi (the sandbox's range: lua::SandboxOptions, which replay does not
// depend on).
std::uint64_t recorded_script_budget(const ReplayRequest& request, std::uint64_t fallback, double lo, double hi);

ReplayResult run_replay(const ReplayRequest& request);

}  // namespace bws::replay
