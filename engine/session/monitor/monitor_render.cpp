// The operator's table, drawn from MonitorState::to_json(): one source for the
// numbers, so the terminal view and the machine-readable view cannot drift.
// Missing values (null in the JSON, NaN in memory) print as "-".
#include "session/monitor/monitor_state.hpp"

#include "core/text.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace bws::monitor {
namespace {

using nlohmann::json;

// A number from the view, formatted; "-" for null, missing or non-finite.
std::string f(const json& j, const char* key, const char* fmt = "%.2f") {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return "-";
  return num(j[key].get<double>(), fmt);
}

// A text from the view, "-" if there is none. Texts come from the session
// (a script's log and phase names, safety texts): control characters in
// them are shown escaped, never sent to the operator's terminal.
std::string s(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_string()) return "-";
  return terminal_safe(j[key].get<std::string>());
}

std::string clock_of(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return "-";
  double t = j[key].get<double>();
  if (!std::isfinite(t)) return "-";
  const char* sign = t < 0 ? "-" : "";
  t = std::fabs(t);
  const auto minutes = static_cast<long>(t / 60);
  char b[48];
  std::snprintf(b, sizeof b, "%s%02ld:%04.1f", sign, minutes, t - 60.0 * static_cast<double>(minutes));
  return b;
}

std::string names(const json& j, const char* key, const char* empty) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_array() || j[key].empty()) return empty;
  std::string out;
  for (const auto& n : j[key]) out += (out.empty() ? "" : ",") + n.get<std::string>();
  return out;
}

// Appends one printf-formatted line.
void line(std::string& out, const char* fmt, ...) __attribute__((format(printf, 2, 3)));
void line(std::string& out, const char* fmt, ...) {
  char b[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(b, sizeof b, fmt, ap);
  va_end(ap);
  out += b;
  out += '\n';
}

void safety_rows(std::string& out, const json& v) {
  const json& sf = v["safety"];
  if (sf.is_null()) {
    line(out, "SAFETY    - (no BWS_SAFETY yet)");
    return;
  }
  line(out, "SAFETY    %s  cause %s  \"%s\"", s(sf, "state").c_str(), s(sf, "cause").c_str(), s(sf, "text").c_str());
  const json& tr = sf["last_transition"];
  if (tr.is_null()) {
    line(out, "          last transition: none");
  } else {
    line(out, "          last transition at %s: %s -> %s  %s: \"%s\"", clock_of(tr, "t_s").c_str(),
         s(tr, "from").c_str(), s(tr, "to").c_str(), s(tr, "cause").c_str(), s(tr, "text").c_str());
  }
  const json& n = sf["last_note"];
  if (!n.is_null())
    line(out, "          last note at %s: %s: \"%s\"", clock_of(n, "t_s").c_str(), s(n, "cause").c_str(),
         s(n, "text").c_str());
}

void lift_rows(std::string& out, const json& v) {
  const json& l = v["lift"];
  if (l.is_null() || !l.contains("mode")) {
    line(out, "LIFT      - (no BWS_LIFT_STATE yet)");
  } else {
    line(out, "LIFT      %s  pos %s m  vel %s m/s  force %s N  r %s  beta %s", s(l, "mode").c_str(),
         f(l, "position_m", "%.3f").c_str(), f(l, "velocity_mps", "%+.3f").c_str(), f(l, "force_n", "%.1f").c_str(),
         f(l, "support_ratio").c_str(), f(l, "beta").c_str());
    const double err_mm = l["following_error_m"].is_number() ? l["following_error_m"].get<double>() * 1e3 : NAN;
    char emcy[16] = "none";
    if (const int code = l.value("error_code", 0); code != 0) std::snprintf(emcy, sizeof emcy, "0x%04X", code);
    line(out, "  drive   %s  %s  following error %s mm  EMCY %s", s(l, "drive_state").c_str(),
         l.value("homed", false) ? "homed" : "NOT HOMED", num(err_mm, "%+.1f").c_str(), emcy);
  }
  if (l.is_object() && l.contains("command")) {
    const json& c = l["command"];
    line(out, "  command %s  pos %s m  force %s N  r %s  beta %s  limited %s", s(c, "mode").c_str(),
         f(c, "position_m", "%.3f").c_str(), f(c, "force_n", "%.1f").c_str(), f(c, "support_ratio").c_str(),
         f(c, "beta").c_str(), names(c, "limited", "none").c_str());
  }
}

void force_belt_protocol_rows(std::string& out, const json& v) {
  const json& h = v["force"];
  const json& sf = v["safety"];
  const json lim = sf.is_object() ? sf["limits"] : json();
  if (h.is_null()) {
    line(out, "HARNESS   - (no BWS_FORCE yet)");
  } else {
    const char* band = h["in_band"].is_null() ? "" : h["in_band"].get<bool>() ? "  in band" : "  OUT OF BAND";
    line(out, "HARNESS   %s N  band %s .. %s N%s  status %s", f(h, "force_n", "%.1f").c_str(),
         f(lim, "force_min_n", "%.0f").c_str(), f(lim, "force_max_n", "%.0f").c_str(), band,
         names(h, "status", "ok").c_str());
  }
  const json& t = v["treadmill"];
  if (t.is_null())
    line(out, "BELT      - (no BWS_TREADMILL yet)");
  else
    line(out, "BELT      commanded %s m/s  actual %s m/s  %s", f(t, "commanded_mps").c_str(), f(t, "actual_mps").c_str(),
         t.value("running", false) ? "running" : "stopped");
  const json& p = v["protocol"];
  if (p.is_null()) {
    line(out, "PROTOCOL  - (no BWS_PROTOCOL yet)");
  } else {
    const json& last = p["last"];
    line(out, "PROTOCOL  phase %s %s  last at %s: %s \"%s\"", f(p, "phase_index", "%.0f").c_str(),
         s(p, "phase").c_str(), clock_of(last, "t_s").c_str(), s(last, "kind").c_str(), s(last, "text").c_str());
  }
}

void imu_rows(std::string& out, const json& v) {
  line(out, "IMU       %-9s %8s %9s %11s  %-16s %s", "sensor", "rate Hz", "valid Hz", "last valid", "status", "health");
  for (const auto& i : v["imu"]) {
    const std::string age = f(i, "last_valid_age_s");
    line(out, "          %-9s %8s %9s %11s  %-16s %s", s(i, "sensor").c_str(), f(i, "rate_hz", "%.1f").c_str(),
         f(i, "valid_rate_hz", "%.1f").c_str(), (age == "-" ? age : age + " s").c_str(),
         names(i, "status", "ok").c_str(), s(i, "health").c_str());
  }
}

void gait_rows(std::string& out, const json& v) {
  line(out, "GAIT      %-6s %6s %8s %6s %9s %8s %9s", "side", "cycle", "at", "dur s", "stance %", "hip ROM", "knee ROM");
  for (const char* side : {"right", "left"}) {
    const json& c = v["gait"][side];
    if (c.is_null()) {
      line(out, "          %-6s %6s", side, "-");
      continue;
    }
    line(out, "          %-6s %6s %8s %6s %9s %8s %9s", side, f(c, "index", "%.0f").c_str(), clock_of(c, "t_s").c_str(),
         f(c, "duration_s").c_str(), f(c, "stance_pct", "%.1f").c_str(), f(c, "hip_rom_deg", "%.1f").c_str(),
         f(c, "knee_rom_deg", "%.1f").c_str());
  }
  const json& p = v["prediction"];
  if (p.is_null()) {
    line(out, "PREDICT   - (no BWS_COM_PREDICTION yet)");
  } else {
    const std::string actual = f(p, "actual_duration_s");
    line(out, "PREDICT   cycle %s %s  predicted %s s  actual %s  model %s", f(p, "cycle_index", "%.0f").c_str(),
         s(p, "side").c_str(), f(p, "duration_s").c_str(), (actual == "-" ? "- (open)" : actual + " s").c_str(),
         s(p, "model_id").c_str());
  }
}

void gains_rows(std::string& out, const json& v) {
  const json& g = v["gains"];
  if (g.is_null()) {
    line(out, "GAINS     - (no BWS_GAINS yet)");
    return;
  }
  line(out,
       "GAINS     since %s  k %s N/m  admittance %s rad/s, damping %s  tracking %s /s  rates beta %s r %s /s  "
       "feed-forward %s",
       clock_of(g, "t_s").c_str(), f(g, "harness_stiffness_npm", "%.0f").c_str(),
       f(g, "admittance_bandwidth_rad_s", "%.1f").c_str(), f(g, "admittance_damping_ratio").c_str(),
       f(g, "tracking_gain_per_s", "%.1f").c_str(), f(g, "beta_rate_per_s").c_str(), f(g, "ratio_rate_per_s").c_str(),
       f(g, "prediction_feedforward").c_str());
}

void loop_rows(std::string& out, const json& v) {
  const json& l = v["loop"];
  if (l.is_null()) {
    line(out, "LOOP      - (no BWS_LOOP yet)");
    return;
  }
  line(out, "LOOP      period %s ms  ticks %s  overruns %s  lateness p99 %s us max %s us  tick max %s us",
       l["period_s"].is_number() ? num(l["period_s"].get<double>() * 1e3, "%.2f").c_str() : "-",
       f(l, "ticks", "%.0f").c_str(), f(l, "overruns", "%.0f").c_str(), f(l, "lateness_p99_us", "%.0f").c_str(),
       f(l, "lateness_max_us", "%.0f").c_str(), f(l, "tick_max_us", "%.0f").c_str());
  line(out, "          ring dropped %s  high water %s/%s", f(l, "ring_dropped", "%.0f").c_str(),
       f(l, "ring_high_water", "%.0f").c_str(), f(l, "ring_capacity", "%.0f").c_str());
}

void channel_rows(std::string& out, const json& v) {
  line(out, "CHANNELS  %-20s %8s %9s %8s", "channel", "rate Hz", "count", "age s");
  for (const auto& c : v["channels"]) {
    std::string flag;
    if (c.value("silent", false)) flag = "  SILENT (> " + f(c, "silent_after_s", "%.1f") + " s)";
    if (c.value("bad", 0) > 0) flag += "  " + f(c, "bad", "%.0f") + " undecodable";
    line(out, "          %-20s %8s %9s %8s%s", s(c, "channel").c_str(), f(c, "rate_hz", "%.1f").c_str(),
         f(c, "count", "%.0f").c_str(), f(c, "age_s").c_str(), flag.c_str());
  }
  if (v["last_bad"].is_string()) line(out, "          last problem: %s", v["last_bad"].get<std::string>().c_str());
}

}  // namespace

std::string render_table(const json& v) {
  std::string out;
  const std::string age = f(v, "last_message_age_s");
  line(out, "bws monitor   session %s   %s messages, last %s", clock_of(v, "session_clock_s").c_str(),
       f(v, "messages", "%.0f").c_str(), age == "-" ? "never" : (age + " s ago").c_str());
  if (v.value("messages", 0) == 0) line(out, "(nothing received yet)");
  safety_rows(out, v);
  lift_rows(out, v);
  force_belt_protocol_rows(out, v);
  imu_rows(out, v);
  gait_rows(out, v);
  gains_rows(out, v);
  loop_rows(out, v);
  channel_rows(out, v);
  return out;
}

}  // namespace bws::monitor
