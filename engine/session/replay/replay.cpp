#include "session/replay/replay.hpp"
#include "core/strict_json.hpp"
#include "core/input_file.hpp"

#include "core/device_config.hpp"
#include "core/error.hpp"
#include "core/mounting.hpp"
#include "session/replay/recorded_plant.hpp"
#include "session/replay/recorded_requests.hpp"
#include "core/sha256.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace bws::replay {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// The recorded session as replay needs it: the body, the sample clock, the
// sensor mounting, the lift, the model.
struct Recorded {
  subject::WalkerConfig walker;
  MountingConfig mounting = MountingConfig::paper_default();
  json subject = nullptr;      // manifest "subject" for the new session
  json protocol = nullptr;
  uint64_t seed = 1;
  std::string model_path, model_id;
  bool lift = false;
  session::Strategy strategy = session::Strategy::ConstantBws;
  double support_ratio = 0.2, beta = 0.5;
  std::string device_source;   // device config file the recording used ("" = the reference)
  json segments = nullptr;
  double sensing_latency_s = 0.0;  // how late the recorded IMU stream was (a live rig's: 0.03)
};

std::string where(const ReplayRequest& r) { return r.manifest_path.empty() ? r.log_path : r.manifest_path; }

double number_at(const json& j, const char* key, const std::string& file, const std::string& path) {
  if (!j.contains(key) || !j[key].is_number())
    throw Error(file + ": " + path + "." + key + " must be a number" +
                (j.contains(key) ? std::string(", got ") + j[key].dump() : std::string(" (missing)")));
  return j[key].get<double>();
}

// An optional entry: `fallback` when absent; present with another type, or
// (for a word) outside `words`, it is damage, named with its place.
double optional_number(const json& j, const char* key, double fallback, const std::string& file, const std::string& path) {
  return j.contains(key) ? number_at(j, key, file, path) : fallback;
}
std::string optional_word(const json& j, const char* key, const char* fallback, const std::string& file,
                          const std::string& path, std::initializer_list<const char*> words = {}) {
  if (!j.contains(key)) return fallback;
  const json& v = j[key];
  bool known = words.size() == 0;
  if (v.is_string())
    for (const char* w : words) known = known || v.get<std::string>() == w;
  if (!v.is_string() || !known) {
    std::string allowed;
    for (const char* w : words) allowed += std::string(allowed.empty() ? "" : ", ") + w;
    throw Error(file + ": " + path + "." + key + " must be " +
                (words.size() == 0 ? std::string("a string") : "one of " + allowed) + ", got " + v.dump());
  }
  return v.get<std::string>();
}

// The body from a subject file, or the manifest's "subject" (bws run) or
// "parameters" (bws simulate) entry.
void body_from_subject(const SubjectFile& s, Recorded& rec) {
  rec.walker.body.height_m = s.height_m;
  rec.walker.body.leg_ratio = s.leg_length_m / s.height_m;
  rec.walker.body.mass_kg = s.mass_kg;
  rec.walker.profile = s.paretic_side ? subject::Profile::Hemiplegic : subject::Profile::Healthy;
  if (s.paretic_side) rec.walker.paretic_side = *s.paretic_side;
  const char* side = !s.paretic_side ? "none" : side_word(*s.paretic_side);
  rec.subject = {{"pseudonym", s.pseudonym}, {"height_m", s.height_m}, {"leg_length_m", s.leg_length_m},
                 {"mass_kg", s.mass_kg}, {"paretic_side", side},
                 {"lovett", s.paretic_side ? lovett_roman(s.lovett) : ""}};
}

void body_from_manifest(const json& m, const std::string& file, Recorded& rec) {
  if (m.contains("subject") && m["subject"].is_object()) {
    const json& s = m["subject"];
    const double h = number_at(s, "height_m", file, "subject");
    rec.walker.body.height_m = h;
    rec.walker.body.leg_ratio = number_at(s, "leg_length_m", file, "subject") / h;
    rec.walker.body.mass_kg = number_at(s, "mass_kg", file, "subject");
    const std::string side = optional_word(s, "paretic_side", "none", file, "subject", {"none", "left", "right"});
    rec.walker.profile = side == "none" ? subject::Profile::Healthy : subject::Profile::Hemiplegic;
    if (side == "left") rec.walker.paretic_side = Side::Left;
    if (side == "right") rec.walker.paretic_side = Side::Right;
    rec.subject = s;
  } else if (m.contains("parameters") && m["parameters"].is_object() && m["parameters"].contains("height_m")) {
    const json& p = m["parameters"];
    rec.walker.body.height_m = number_at(p, "height_m", file, "parameters");
    rec.walker.body.leg_ratio = number_at(p, "leg_ratio", file, "parameters");
    rec.walker.body.mass_kg = number_at(p, "mass_kg", file, "parameters");
    rec.walker.profile = optional_word(p, "profile", "healthy", file, "parameters", {"healthy", "hemiplegic"}) == "healthy"
                             ? subject::Profile::Healthy
                             : subject::Profile::Hemiplegic;
    rec.walker.paretic_side =
        optional_word(p, "paretic_side", "r", file, "parameters", {"r", "l"}) == "l" ? Side::Left : Side::Right;
    const bool healthy = rec.walker.profile == subject::Profile::Healthy;
    rec.subject = {{"pseudonym", m.value("session_id", "")},
                   {"height_m", rec.walker.body.height_m},
                   {"leg_length_m", rec.walker.body.leg_ratio * rec.walker.body.height_m},
                   {"mass_kg", rec.walker.body.mass_kg},
                   {"paretic_side", healthy ? "none" : rec.walker.paretic_side == Side::Left ? "left" : "right"},
                   {"lovett", healthy ? "" : optional_word(p, "severity", "", file, "parameters")}};
    if (p.contains("nominal_mounting") && p["nominal_mounting"].is_object())
      for (int k = 0; k < kNumSegments; ++k) {
        const char* seg = segment_name(static_cast<Segment>(k));
        if (p["nominal_mounting"].contains(seg))
          rec.mounting.sensor[static_cast<size_t>(k)] =
              parse_mounting(optional_word(p["nominal_mounting"], seg, "", file, "parameters.nominal_mounting"));
      }
  } else {
    throw Error(file + ": the manifest has neither \"subject\" nor \"parameters\" with the body; pass --subject");
  }
  if (m.contains("parameters") && m["parameters"].is_object()) {
    const json& p = m["parameters"];
    rec.walker.stand_s = optional_number(p, "stand_s", rec.walker.stand_s, file, "parameters");
    rec.walker.rate_hz = optional_number(p, "rate_hz", rec.walker.rate_hz, file, "parameters");
    rec.walker.speed_mps = optional_number(p, "speed_mps", rec.walker.speed_mps, file, "parameters");
    if (p.contains("sensing_latency_s")) {
      const double latency = number_at(p, "sensing_latency_s", file, "parameters");
      if (!(latency >= 0.0 && latency <= 1.0))
        throw Error(file + ": parameters.sensing_latency_s must be within [0, 1] s, got " + p["sensing_latency_s"].dump());
      rec.sensing_latency_s = latency;
    }
  }
}

// The recorded model, if its file is still the one that was used.
void model_from_manifest(const json& m, const std::string& file, Recorded& rec) {
  if (!m.contains("model") || !m["model"].is_object()) return;
  const json& mm = m["model"];
  rec.model_path = optional_word(mm, "path", "", file, "model");
  rec.model_id = optional_word(mm, "id", "", file, "model");
  if (rec.model_path.empty()) return;
  if (!std::ifstream(rec.model_path))
    throw Error(file + ": the recorded model " + rec.model_path + " is not there any more; pass --model or --no-model");
  require_regular_file(rec.model_path, file + ": the recorded model " + rec.model_path);
  const auto at = rec.model_id.find("@sha256:");
  if (at != std::string::npos) {
    const std::string want = rec.model_id.substr(at + 8);
    const std::string have = file_sha256_hex(rec.model_path);
    if (want != have)
      throw Error(file + ": the recorded model " + rec.model_path + " has changed since (sha256 " + have +
                  ", recorded " + want + "); pass --model to replay with it on purpose");
  }
}

Recorded recorded_setup(const ReplayRequest& r) {
  Recorded rec;
  const json& m = r.manifest;
  const std::string file = where(r);
  if (m.is_object()) {
    if (m.value("format", "") != "bws-session/1")
      throw Error(file + ": not a bws session manifest (format " +
                  (m.contains("format") ? m["format"].dump() : std::string("missing")) + ", expected \"bws-session/1\")");
    body_from_manifest(m, file, rec);
    if (m.contains("seed")) {
      if (!m["seed"].is_number_unsigned())
        throw Error(file + ": seed must be a non-negative integer, got " + m["seed"].dump());
      rec.seed = m["seed"].get<uint64_t>();
    }
    if (m.contains("protocol")) rec.protocol = m["protocol"];
    if (m.contains("segments")) rec.segments = m["segments"];
    if (m.contains("lift") && m["lift"].is_object()) {
      const json& l = m["lift"];
      rec.lift = true;
      rec.strategy = session::parse_strategy(optional_word(l, "strategy", "constant", file, "lift"));
      rec.support_ratio = optional_number(l, "support_ratio", rec.support_ratio, file, "lift");
      rec.beta = optional_number(l, "beta", rec.beta, file, "lift");
    }
    if (m.contains("device_config") && m["device_config"].is_object())
      rec.device_source = optional_word(m["device_config"], "source", "", file, "device_config");
    if (!r.no_model && r.model_path.empty()) model_from_manifest(m, file, rec);
  }
  if (r.subject) body_from_subject(*r.subject, rec);
  if (!m.is_object() && !r.subject)
    throw Error(r.log_path + ": no manifest next to the log gives the subject's body; pass --subject SUBJECT.json");
  if (!r.model_path.empty()) rec.model_path = r.model_path;
  if (r.no_model) rec.model_path.clear();
  // The body is the recorded subject's, checked as a subject file is; the
  // walker's narrower body model does not bind, because the samples come
  // from the log (a live session's subject may lie outside it).
  const subject::Anthropometrics& body = rec.walker.body;
  check_body(body.height_m, body.leg_ratio * body.height_m, body.mass_kg,
             r.subject ? r.subject->source : file + ": the recorded subject");
  rec.walker.validate_without_body();
  return rec;
}

}  // namespace

json recorded_subject(const ReplayRequest& request) { return recorded_setup(request).subject; }

std::uint64_t recorded_script_budget(const ReplayRequest& r, std::uint64_t fallback, double lo, double hi) {
  if (!r.manifest.is_object() || !r.manifest.contains("protocol") || !r.manifest["protocol"].is_object())
    return fallback;
  const double n = optional_number(r.manifest["protocol"], "instruction_budget", static_cast<double>(fallback),
                                   where(r), "protocol");
  if (!(n >= lo && n <= hi))
    throw Error(where(r) + ": protocol.instruction_budget must be " + strict_json::number_text(lo) + " .. " +
                strict_json::number_text(hi) +
                ", got " + json(n).dump());
  return static_cast<std::uint64_t>(n);
}

json manifest_next_to(const std::string& log_path, std::string* manifest_path) {
  const fs::path p = fs::path(log_path).parent_path() / "manifest.json";
  require_regular_file(p.string(), p.string());
  std::ifstream in(p);
  if (!in) return nullptr;
  std::stringstream ss;
  ss << in.rdbuf();
  if (manifest_path) *manifest_path = p.string();
  strict_json::require_shallow(ss.str(), p.string());
  try {
    return json::parse(ss.str());
  } catch (const json::exception& e) {
    throw Error(p.string() + ": not valid JSON: " + e.what());
  }
}

ReplayResult run_replay(const ReplayRequest& r) {
  if (!std::ifstream(r.log_path)) throw Error(r.log_path + ": cannot read the log");
  const Recorded rec = recorded_setup(r);
  if (r.resimulate && !r.sim_plant) throw Error("replay: --resimulate needs the simulated plant");
  // The recorded devices are read unless the plant is resimulated; a log
  // without them simply leaves their queues empty.
  RecordedLog log(r.log_path, {!r.resimulate, r.script == nullptr});
  log.fill_until(0);
  // A lift if the recording had one (manifest, or its drive reports in the
  // first look-ahead), or the plant is resimulated.
  const bool lift = r.resimulate || rec.lift || !log.lift_state.empty();
  if (r.resimulate && log.truth.empty())
    throw Error(r.log_path + ": --resimulate needs the recorded pelvis path (BWS_TRUTH), and this log has none");
  if (log.imu.empty() && log.eof()) throw Error(r.log_path + ": no IMU samples (BWS_IMU) to replay");

  LogSampleSource source(log, rec.walker.rate_hz, rec.walker.stand_s,
                         rec.walker.body.leg_ratio * rec.walker.body.height_m, rec.walker.speed_mps);
  source.set_sensing_latency_s(rec.sensing_latency_s);
  RecordedRequests recorded(log, rec.segments);

  session::SimulateOptions o;
  o.walker = rec.walker;
  o.mounting = rec.mounting;
  o.seed = rec.seed;
  o.duration_s = 30 * 24 * 3600.0;  // the log decides
  o.out_dir = r.out_dir;
  o.kind = "replay";
  o.write_csv = r.write_csv;
  o.model_path = rec.model_path;
  o.source = &source;
  o.driver = r.script ? r.script : &recorded;
  // A script rests as `bws run` does; the recorded requests rest until the
  // recording ends (it holds its rest).
  o.rest_s = r.script ? 3.0 : o.duration_s;
  if (lift) {
    session::LiftSessionOptions l;
    l.strategy = rec.strategy;
    l.support_ratio = rec.support_ratio;
    l.beta = rec.beta;
    // The recorded session's first request is the one it started with.
    if (!log.request.empty() && log.request.front().utime <= 0) {
      const session_request_t& q = log.request.front();
      l.strategy = session::strategy_of_request(q.strategy);
      l.support_ratio = q.support_ratio;
      l.beta = q.beta;
      l.height_offset_m = q.height_offset_m;
    }
    // ... and so are its gains (a gains file, or the defaults it had).
    if (!log.gains.empty() && log.gains.front().utime <= 0) {
      const motion::ControllerGains g = session::with_recorded_gains(l.gains, log.gains.front());
      try {
        motion::validate(g);
      } catch (const Error& e) {
        throw Error(r.log_path + ": the session's starting gains (BWS_GAINS) are refused: " + e.what());
      }
      l.gains = g;
    }
    if (!rec.device_source.empty()) l.device = load_device_config(rec.device_source);
    l.make_plant = r.resimulate ? r.sim_plant : recorded_plant_factory(log);
    o.lift = l;
  }
  json replay = {{"source_log", fs::absolute(r.log_path).lexically_normal().string()},
                 {"source_log_sha256", file_sha256_hex(r.log_path)},
                 {"resimulate", r.resimulate},
                 {"driver", r.script ? "script" : "recorded requests"}};
  if (r.manifest.is_object()) replay["source_session"] = r.manifest.value("session_id", "");
  o.manifest_extra = {{"replay", replay}};
  if (!rec.subject.is_null()) o.manifest_extra["subject"] = rec.subject;
  if (r.script) o.manifest_extra["protocol"] = r.script_manifest;
  else if (!rec.protocol.is_null()) o.manifest_extra["protocol"] = rec.protocol;

  if (r.on_progress) o.on_progress = [&](double t_s) { r.on_progress(log.fraction_read(), t_s); };
  o.manifest_at_end = [&]() {
    const LogSourceStats& st = source.stats();
    json issues = log.issues();
    return json{{"replay_stats",
                 {{"samples", st.samples},
                  {"gap_samples", st.gap_samples},
                  {"invalid_sensor_samples", st.invalid_sensor_samples},
                  {"dropped_imu", st.dropped_imu},
                  {"ignored_events", log.ignored_events()},
                  {"source_issues", issues}}}};
  };

  SimClock clock;
  ReplayResult out;
  out.lift = lift;
  out.summary = session::run_simulation(o, clock, std::time(nullptr));
  out.source = source.stats();
  out.issues = log.issues();
  return out;
}

}  // namespace bws::replay
