// The script API table and its C implementations. Each function finds the host
// in upvalue 1 and its own table entry in upvalue 2 (for error messages that
// name it "bws.module.name"), so a call costs one closure call and no lookups.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <string>

#include <lua.hpp>

#include "core/error.hpp"
#include "lua/api.hpp"
#include "lua/sandbox.hpp"

namespace bws::lua {

namespace {

ScriptHost& host_of(lua_State* L) { return *static_cast<ScriptHost*>(lua_touserdata(L, lua_upvalueindex(1))); }
const ApiFunction& entry_of(lua_State* L) {
  return *static_cast<const ApiFunction*>(lua_touserdata(L, lua_upvalueindex(2)));
}

// Raises "where: bad argument #i to 'bws.m.f' (what)"; `what` is on the stack top.
int arg_error_top(lua_State* L, int i) {
  return luaL_error(L, "bad argument #%d to '%s' (%s)", i, entry_of(L).full_name.c_str(), lua_tostring(L, -1));
}

double check_number(lua_State* L, int i) {
  if (lua_type(L, i) != LUA_TNUMBER) {
    lua_pushfstring(L, "number expected, got %s", luaL_typename(L, i));
    arg_error_top(L, i);
  }
  const double v = lua_tonumber(L, i);
  if (std::isnan(v)) {
    lua_pushliteral(L, "number expected, got NaN");
    arg_error_top(L, i);
  }
  if (std::isinf(v)) {
    lua_pushfstring(L, "finite number expected, got %s", v > 0 ? "inf" : "-inf");
    arg_error_top(L, i);
  }
  return v;
}

const char* check_string(lua_State* L, int i) {
  if (lua_type(L, i) != LUA_TSTRING) {
    lua_pushfstring(L, "string expected, got %s", luaL_typename(L, i));
    arg_error_top(L, i);
  }
  // Names, labels, log texts and paths travel on as C strings (and as LCM
  // strings, which end at a NUL): a NUL inside would silently cut them.
  std::size_t n = 0;
  const char* s = lua_tolstring(L, i, &n);
  if (std::strlen(s) != n) {
    lua_pushfstring(L, "string holds a NUL byte at position %I", static_cast<lua_Integer>(std::strlen(s) + 1));
    arg_error_top(L, i);
  }
  return s;
}

// Pushes 'text', cut short as 'first 40 bytes...' (N bytes): a script's
// megabyte string is not echoed into an error (and from there into the capture).
void push_quoted(lua_State* L, const char* text, std::size_t n) {
  constexpr std::size_t kEchoed = 40;
  lua_pushliteral(L, "'");
  lua_pushlstring(L, text, std::min(n, kEchoed));
  if (n > kEchoed)
    lua_pushfstring(L, "...' (%I bytes)", static_cast<lua_Integer>(n));
  else
    lua_pushliteral(L, "'");
  lua_concat(L, 3);
}

// One of a fixed list of words (null-terminated list).
const char* check_word(lua_State* L, int i, const char* const* words, const char* fallback) {
  const char* s = (fallback != nullptr && lua_isnoneornil(L, i)) ? fallback : check_string(L, i);
  for (const char* const* w = words; *w != nullptr; ++w)
    if (std::strcmp(s, *w) == 0) return s;
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  luaL_addstring(&b, "expected ");
  for (const char* const* w = words; *w != nullptr; ++w) {
    if (w != words) luaL_addstring(&b, w[1] == nullptr ? " or " : ", ");
    luaL_addchar(&b, '\'');
    luaL_addstring(&b, *w);
    luaL_addchar(&b, '\'');
  }
  luaL_addstring(&b, ", got ");
  luaL_pushresult(&b);
  push_quoted(L, s, std::strlen(s));
  lua_concat(L, 2);
  return (arg_error_top(L, i), nullptr);
}

const char* const kSides[] = {"right", "left", "any", nullptr};
const char* const kModes[] = {"constant", "vcha", "blend", nullptr};

// Runs a host call; a C++ exception becomes a Lua error naming the caller's
// line. The message is copied to a fixed buffer, and the body builds its
// result within the binding reserve (sandbox.hpp), so nothing owning is alive
// when a Lua error unwinds.
template <class F>
int guarded(lua_State* L, F&& body) {
  char message[1024];
  message[0] = '\0';
  int n = 0;
  {
    const BindingAllocation reserve(L);
    try {
      n = body();
    } catch (const std::exception& e) {
      std::snprintf(message, sizeof message, "%s: %s", entry_of(L).full_name.c_str(), e.what());
    }
  }
  if (message[0] != '\0') return luaL_error(L, "%s", message);
  return n;
}

void set_number(lua_State* L, const char* k, double v) {
  lua_pushnumber(L, v);
  lua_setfield(L, -2, k);
}
void set_integer(lua_State* L, const char* k, lua_Integer v) {
  lua_pushinteger(L, v);
  lua_setfield(L, -2, k);
}
void set_bool(lua_State* L, const char* k, bool v) {
  lua_pushboolean(L, v ? 1 : 0);
  lua_setfield(L, -2, k);
}
void set_string(lua_State* L, const char* k, const std::string& v) {
  lua_pushlstring(L, v.data(), v.size());
  lua_setfield(L, -2, k);
}

// A request through the envelope: report a clip, return (granted, clipped).
int push_granted(lua_State* L, const Granted& g) {
  if (g.clipped) host_of(L).report_clip(entry_of(L).full_name, g);
  lua_pushnumber(L, g.granted);
  lua_pushboolean(L, g.clipped ? 1 : 0);
  return 2;
}

int l_clock_now(lua_State* L) {
  return guarded(L, [&] {
    lua_pushnumber(L, host_of(L).now_s());
    return 1;
  });
}

int l_session_info(lua_State* L) {
  return guarded(L, [&] {
    const SessionInfo s = host_of(L).session();
    lua_createtable(L, 0, 5);
    set_string(L, "session_dir", s.session_dir);
    set_string(L, "protocol", s.protocol);
    set_integer(L, "seed", static_cast<lua_Integer>(s.seed));
    set_bool(L, "simulated", s.simulated);
    set_bool(L, "clinic", s.clinic);
    return 1;
  });
}

int l_subject_info(lua_State* L) {
  return guarded(L, [&] {
    const SubjectInfo s = host_of(L).subject();
    lua_createtable(L, 0, 6);
    set_string(L, "pseudonym", s.pseudonym);
    set_number(L, "height_m", s.height_m);
    set_number(L, "leg_length_m", s.leg_length_m);
    set_number(L, "mass_kg", s.mass_kg);
    set_string(L, "paretic_side", s.paretic_side);
    set_string(L, "lovett", s.lovett);
    return 1;
  });
}

int l_imu_list(lua_State* L) {
  return guarded(L, [&] {
    const std::vector<ImuStatus> imus = host_of(L).imus();
    lua_createtable(L, static_cast<int>(imus.size()), 0);
    for (std::size_t i = 0; i < imus.size(); ++i) {
      lua_pushlstring(L, imus[i].segment.data(), imus[i].segment.size());
      lua_rawseti(L, -2, static_cast<lua_Integer>(i + 1));
    }
    return 1;
  });
}

int l_imu_status(lua_State* L) {
  const char* segment = check_string(L, 1);
  bool found = false;
  const int n = guarded(L, [&] {
    for (const ImuStatus& s : host_of(L).imus()) {
      if (s.segment != segment) continue;
      found = true;
      lua_createtable(L, 0, 5);
      set_string(L, "segment", s.segment);
      set_bool(L, "healthy", s.healthy);
      set_number(L, "rate_hz", s.rate_hz);
      set_number(L, "age_s", s.age_s);
      lua_createtable(L, 4, 0);
      for (int k = 0; k < 4; ++k) {
        lua_pushnumber(L, s.quaternion_xyzw[static_cast<std::size_t>(k)]);
        lua_rawseti(L, -2, k + 1);
      }
      lua_setfield(L, -2, "quaternion");
      return 1;
    }
    return 0;
  });
  if (!found) {
    lua_pushliteral(L, "unknown IMU segment ");
    push_quoted(L, segment, std::strlen(segment));
    lua_concat(L, 2);
    return arg_error_top(L, 1);
  }
  return n;
}

int l_imu_health(lua_State* L) {
  return guarded(L, [&] {
    const std::vector<ImuStatus> imus = host_of(L).imus();
    bool all = true;
    lua_pushnil(L);  // the stack slot of the first result, set once the loop knows it
    lua_newtable(L);
    lua_Integer k = 0;
    for (const ImuStatus& s : imus) {
      if (s.healthy) continue;
      all = false;
      lua_pushlstring(L, s.segment.data(), s.segment.size());
      lua_rawseti(L, -2, ++k);
    }
    lua_pushboolean(L, all ? 1 : 0);
    lua_replace(L, -3);
    return 2;
  });
}

int l_kinematics_angles(lua_State* L) {
  return guarded(L, [&] {
    const JointAngles a = host_of(L).joint_angles();
    lua_createtable(L, 0, 9);
    set_number(L, "hip_flexion_r", a.hip_flexion_r);
    set_number(L, "hip_flexion_l", a.hip_flexion_l);
    set_number(L, "knee_flexion_r", a.knee_flexion_r);
    set_number(L, "knee_flexion_l", a.knee_flexion_l);
    set_number(L, "hip_abduction_r", a.hip_abduction_r);
    set_number(L, "hip_abduction_l", a.hip_abduction_l);
    set_number(L, "hip_rotation_r", a.hip_rotation_r);
    set_number(L, "hip_rotation_l", a.hip_rotation_l);
    set_bool(L, "valid", a.valid);
    return 1;
  });
}

int l_kinematics_cycles_completed(lua_State* L) {
  const char* side = check_word(L, 1, kSides, "any");
  return guarded(L, [&] {
    lua_pushinteger(L, host_of(L).cycles_completed(side));
    return 1;
  });
}

int l_estimator_model(lua_State* L) {
  return guarded(L, [&] {
    const std::string m = host_of(L).model_name();
    lua_pushlstring(L, m.data(), m.size());
    return 1;
  });
}

int l_estimator_prediction(lua_State* L) {
  return guarded(L, [&] {
    const PredictionInfo p = host_of(L).prediction();
    lua_createtable(L, 0, 5);
    set_bool(L, "valid", p.valid);
    set_integer(L, "cycle_index", p.cycle_index);
    set_number(L, "duration_s", p.duration_s);
    set_number(L, "latency_ms", p.latency_ms);
    lua_createtable(L, static_cast<int>(p.com_height_m.size()), 0);
    for (std::size_t i = 0; i < p.com_height_m.size(); ++i) {
      lua_pushnumber(L, p.com_height_m[i]);
      lua_rawseti(L, -2, static_cast<lua_Integer>(i + 1));
    }
    lua_setfield(L, -2, "com_height_m");
    return 1;
  });
}

int l_estimator_swap_model(lua_State* L) {
  const char* path = check_string(L, 1);
  return guarded(L, [&] {
    host_of(L).swap_model(path);
    return 0;
  });
}

int l_lift_mode(lua_State* L) {
  return guarded(L, [&] {
    const std::string m = host_of(L).lift().mode;
    lua_pushlstring(L, m.data(), m.size());
    return 1;
  });
}

int l_lift_set_mode(lua_State* L) {
  const char* mode = check_word(L, 1, kModes, nullptr);
  return guarded(L, [&] {
    ScriptHost& h = host_of(L);
    const Granted g = h.set_lift_mode(mode);
    if (g.clipped) h.report_clip(entry_of(L).full_name, g);
    const std::string now = g.clipped ? h.lift().mode : std::string(mode);
    lua_pushlstring(L, now.data(), now.size());
    lua_pushboolean(L, g.clipped ? 1 : 0);
    return 2;
  });
}

int l_lift_set_support_ratio(lua_State* L) {
  const double r = check_number(L, 1);
  return guarded(L, [&] { return push_granted(L, host_of(L).set_support_ratio(r)); });
}

int l_lift_set_beta(lua_State* L) {
  const double beta = check_number(L, 1);
  return guarded(L, [&] { return push_granted(L, host_of(L).set_beta(beta)); });
}

int l_lift_set_height_offset(lua_State* L) {
  const double m = check_number(L, 1);
  return guarded(L, [&] { return push_granted(L, host_of(L).set_height_offset(m)); });
}

int l_lift_status(lua_State* L) {
  return guarded(L, [&] {
    const LiftStatus s = host_of(L).lift();
    lua_createtable(L, 0, 8);
    set_string(L, "mode", s.mode);
    set_number(L, "support_ratio", s.support_ratio);
    set_number(L, "beta", s.beta);
    set_number(L, "height_offset_m", s.height_offset_m);
    set_number(L, "position_m", s.position_m);
    set_number(L, "force_n", s.force_n);
    set_string(L, "safety_state", s.safety_state);
    set_string(L, "safety_cause", s.safety_cause);
    return 1;
  });
}

// The tunable gains, by their Lua names (bws.Gains).
struct GainField {
  const char* name;
  double GainsInfo::*member;
};
const GainField kGainFields[] = {
    {"admittance_bandwidth", &GainsInfo::admittance_bandwidth_rad_s},
    {"admittance_damping", &GainsInfo::admittance_damping_ratio},
    {"tracking_gain", &GainsInfo::tracking_gain_per_s},
    {"beta_rate", &GainsInfo::beta_rate_per_s},
    {"ratio_rate", &GainsInfo::ratio_rate_per_s},
    {"prediction_feedforward", &GainsInfo::prediction_feedforward},
};

int l_lift_gains(lua_State* L) {
  return guarded(L, [&] {
    const GainsInfo g = host_of(L).gains();
    if (!g.available) {
      lua_pushnil(L);
      return 1;
    }
    lua_createtable(L, 0, static_cast<int>(std::size(kGainFields)));
    for (const GainField& f : kGainFields) set_number(L, f.name, g.*f.member);
    return 1;
  });
}

int l_lift_set_gains(lua_State* L) {
  if (lua_type(L, 1) != LUA_TTABLE) {
    lua_pushfstring(L, "table of gains expected, got %s", luaL_typename(L, 1));
    return arg_error_top(L, 1);
  }
  GainsInfo req;
  for (const GainField& f : kGainFields) req.*f.member = std::nan("");
  // Every key must be a known gain: a typo must not pass silently.
  lua_pushnil(L);
  while (lua_next(L, 1) != 0) {
    const GainField* field = nullptr;
    if (lua_type(L, -2) == LUA_TSTRING)
      for (const GainField& f : kGainFields)
        if (std::strcmp(lua_tostring(L, -2), f.name) == 0) field = &f;
    if (field == nullptr) {
      std::size_t n = 0;
      const char* key = luaL_tolstring(L, -2, &n);
      const int before = lua_gettop(L);
      lua_pushliteral(L, "unknown gain ");
      push_quoted(L, key, n);
      lua_pushliteral(L, " (known: ");
      for (const GainField& f : kGainFields) {
        lua_pushstring(L, f.name);
        if (&f != &kGainFields[std::size(kGainFields) - 1]) lua_pushliteral(L, ", ");
      }
      lua_pushliteral(L, ")");
      // Built on the Lua stack: the error below unwinds by longjmp, past any
      // C++ object still alive here (a std::string leaked on every such error).
      lua_concat(L, lua_gettop(L) - before);
      return arg_error_top(L, 1);
    }
    if (lua_type(L, -1) != LUA_TNUMBER || !std::isfinite(lua_tonumber(L, -1))) {
      lua_pushfstring(L, "gain '%s': finite number expected, got %s", field->name, luaL_tolstring(L, -1, nullptr));
      return arg_error_top(L, 1);
    }
    req.*field->member = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  return guarded(L, [&] {
    ScriptHost& h = host_of(L);
    const Granted g = h.set_gains(req);
    if (g.clipped) h.report_clip(entry_of(L).full_name, g);
    lua_pushboolean(L, g.clipped ? 0 : 1);
    if (g.clipped) {
      lua_pushlstring(L, g.limit.data(), g.limit.size());
      return 2;
    }
    return 1;
  });
}

int l_treadmill_speed(lua_State* L) {
  return guarded(L, [&] {
    lua_pushnumber(L, host_of(L).treadmill_speed());
    return 1;
  });
}

int l_treadmill_set_speed(lua_State* L) {
  const double mps = check_number(L, 1);
  const double ramp = lua_isnoneornil(L, 2) ? 0.0 : check_number(L, 2);
  if (ramp < 0) {
    lua_pushfstring(L, "ramp must be >= 0 m/s^2 (0 = the device's limit), got %f", ramp);
    return arg_error_top(L, 2);
  }
  return guarded(L, [&] { return push_granted(L, host_of(L).set_treadmill_speed(mps, ramp)); });
}

// Text a protocol puts into the capture (marks, notes, phases, log lines,
// segment names) is bounded per call and per session: each call is cheap and
// well inside the instruction budget, and one step of
// `bws.protocol.log(string.rep("L", 4000))` in a loop wrote 3.1 GB.
constexpr size_t kMaxTextBytes = 16 * 1024;             // one call
constexpr lua_Integer kMaxSessionTextBytes = 16 << 20;  // one Lua state (a session)
const char kTextUsedKey[] = "bws.api.text_bytes";       // registry: bytes so far

template <void (ScriptHost::*Method)(const std::string&)>
int l_string_command(lua_State* L) {
  const char* s = check_string(L, 1);
  const size_t n = lua_rawlen(L, 1);
  if (n > kMaxTextBytes) {
    lua_pushfstring(L, "text of %I bytes is longer than the %I allowed", static_cast<lua_Integer>(n),
                    static_cast<lua_Integer>(kMaxTextBytes));
    return arg_error_top(L, 1);
  }
  lua_getfield(L, LUA_REGISTRYINDEX, kTextUsedKey);
  const lua_Integer used = lua_tointeger(L, -1) + static_cast<lua_Integer>(n);
  lua_pop(L, 1);
  if (used > kMaxSessionTextBytes)
    return luaL_error(L, "%s: the protocol's text (marks, notes, phases, log lines) passed %I MiB in this session; a "
                         "protocol logs its plan, not a stream", entry_of(L).full_name.c_str(),
                      static_cast<lua_Integer>(kMaxSessionTextBytes >> 20));
  lua_pushinteger(L, used);
  lua_setfield(L, LUA_REGISTRYINDEX, kTextUsedKey);
  return guarded(L, [&] {
    (host_of(L).*Method)(s);
    return 0;
  });
}

int l_capture_stop(lua_State* L) {
  return guarded(L, [&] {
    host_of(L).capture_stop();
    return 0;
  });
}

std::vector<ApiFunction> build_functions() {
  std::vector<ApiFunction> f = {
      {"clock", "now", "Seconds on the session clock.", {}, {{"now", "number", "s", "Session time."}}, l_clock_now, {}},
      {"session", "info", "The running session: folder, protocol file, seed and mode.", {},
       {{"info", "bws.SessionInfo", "", "A fresh table."}}, l_session_info, {}},
      {"subject", "info", "The subject's pseudonym, anthropometry and impairment.", {},
       {{"info", "bws.SubjectInfo", "", "A fresh table."}}, l_subject_info, {}},
      {"imu", "list", "The segments that carry an IMU.", {},
       {{"segments", "string[]", "", "Segment names, e.g. \"pelvis\", \"thigh_r\"."}}, l_imu_list, {}},
      {"imu", "status", "One IMU's freshness, rate and latest orientation.",
       {{"segment", "string", "", "A name from bws.imu.list(); an unknown name is an error."}},
       {{"status", "bws.ImuStatus", "", "A fresh table."}}, l_imu_status, {}},
      {"imu", "health", "Whether every IMU delivers fresh samples.", {},
       {{"all_healthy", "boolean", "", "True when no IMU is stale."},
        {"unhealthy", "string[]", "", "The stale segments."}},
       l_imu_health, {}},
      {"kinematics", "angles", "The latest joint angles.", {},
       {{"angles", "bws.JointAngles", "", "A fresh table."}}, l_kinematics_angles, {}},
      {"kinematics", "cycles_completed", "How many gait cycles have finished so far.",
       {{"side", "\"right\"|\"left\"|\"any\"", "", "Which leg; default \"any\".", true}},
       {{"count", "integer", "", "Completed cycles of that side."}}, l_kinematics_cycles_completed, {}},
      {"estimator", "model", "The CoM model in use.", {}, {{"name", "string", "", "The model's name."}},
       l_estimator_model, {}},
      {"estimator", "prediction", "The latest CoM-height prediction for the next cycle.", {},
       {{"prediction", "bws.PredictionInfo", "", "A fresh table."}}, l_estimator_prediction, {}},
      {"estimator", "swap_model", "Swaps the CoM model at the next cycle boundary.",
       {{"path", "string", "", "The model file; a bad file is an error naming it."}}, {}, l_estimator_swap_model, {}},
      {"lift", "mode", "The lift's control mode.", {},
       {{"mode", "string", "", "\"constant\", \"vcha\", \"blend\", \"hold\", \"idle\", ..."}}, l_lift_mode, {}},
      {"lift", "set_mode", "Requests a control mode; the envelope may refuse it.",
       {{"mode", "\"constant\"|\"vcha\"|\"blend\"", "", "The requested mode."}},
       {{"mode", "string", "", "The mode in effect afterwards."},
        {"clipped", "boolean", "", "True if the request was refused."}},
       l_lift_set_mode, {}},
      {"lift", "set_support_ratio", "Requests the share of body weight the lift carries.",
       {{"ratio", "number", "1", "Requested support ratio (0 = none)."}},
       {{"granted", "number", "1", "The ratio in effect."}, {"clipped", "boolean", "", "True if the envelope clipped it."}},
       l_lift_set_support_ratio, {}},
      {"lift", "set_beta", "Requests the blend between VCHA (1) and admittance (0).",
       {{"beta", "number", "1", "Requested blend ratio."}},
       {{"granted", "number", "1", "The blend in effect."}, {"clipped", "boolean", "", "True if the envelope clipped it."}},
       l_lift_set_beta, {}},
      {"lift", "set_height_offset", "Requests an offset of the harness height.",
       {{"offset", "number", "m", "Requested offset (+ up)."}},
       {{"granted", "number", "m", "The offset in effect."}, {"clipped", "boolean", "", "True if the envelope clipped it."}},
       l_lift_set_height_offset, {}},
      {"lift", "status", "The lift's mode, set points, position, force and safety state.", {},
       {{"status", "bws.LiftStatus", "", "A fresh table."}}, l_lift_status, {}},
      {"lift", "gains", "The controller gains that may be tuned live.", {},
       {{"gains", "bws.Gains|nil", "", "A fresh table; nil in a session without a lift."}}, l_lift_gains, {}},
      {"lift", "set_gains", "Tunes controller gains live; a value outside its allowed range refuses the whole request.",
       {{"gains", "bws.Gains", "", "The gains to change (others stay); an unknown name is an error."}},
       {{"ok", "boolean", "", "True if applied; false if refused (reported on BWS_SAFETY)."},
        {"reason", "string|nil", "", "Why it was refused (the gain, its value and its allowed range)."}},
       l_lift_set_gains, {}},
      {"treadmill", "speed", "The belt speed.", {}, {{"speed", "number", "m/s", "Measured belt speed."}},
       l_treadmill_speed, {}},
      {"treadmill", "set_speed", "Requests a belt speed, reached with the given ramp.",
       {{"speed", "number", "m/s", "Requested belt speed."},
        {"ramp", "number", "m/s^2", "Acceleration; default 0 = the device's limit.", true}},
       {{"granted", "number", "m/s", "The speed in effect."}, {"clipped", "boolean", "", "True if the envelope clipped it."}},
       l_treadmill_set_speed, {}},
      {"capture", "mark", "Puts a named mark into the capture.", {{"label", "string", "", "The mark."}}, {},
       l_string_command<&ScriptHost::mark>, {}},
      {"capture", "annotate", "Adds a free-text note to the capture.", {{"text", "string", "", "The note."}}, {},
       l_string_command<&ScriptHost::annotate>, {}},
      {"capture", "start", "Starts a named capture segment, stopping the one open, if any (segments do not nest).", {{"segment", "string", "", "The segment's name."}}, {},
       l_string_command<&ScriptHost::capture_start>, {}},
      {"capture", "stop", "Stops the current capture segment (with none open it does nothing); one still open when the session ends is stopped then.", {}, {}, l_capture_stop, {}},
      {"protocol", "phase", "Enters a named protocol phase (BWS_PROTOCOL).", {{"name", "string", "", "The phase."}}, {},
       l_string_command<&ScriptHost::phase>, {}},
      {"protocol", "log", "Writes a line to the session log.", {{"text", "string", "", "The line."}}, {},
       l_string_command<&ScriptHost::log>, {}},
      // Defined by the protocol runner's Lua prelude.
      {"wait", "seconds", "Waits (yields to the session) for a time on the runner's step clock.",
       {{"seconds", "number", "s", "How long; >= 0."}}, {}, nullptr, {}},
      {"wait", "cycles", "Waits until more gait cycles have finished.",
       {{"n", "integer", "", "How many more; >= 0."},
        {"side", "\"right\"|\"left\"|\"any\"", "", "Which leg; default \"any\".", true}},
       {}, nullptr, {}},
      {"wait", "condition", "Waits until a function returns true; it is called once per step.",
       {{"predicate", "fun(): boolean", "", "Checked now and then at every step."}}, {}, nullptr, {}},
      {"", "on_cycle", "Calls a function for every finished gait cycle (it may not wait).",
       {{"callback", "fun(ev: bws.CycleEvent)", "", "Receives a fresh table per cycle."}}, {}, nullptr, {}},
      {"", "on_safety", "Calls a function when the safety state changes (it may not wait).",
       {{"callback", "fun(state: string, cause: string)", "", "\"normal\", \"degrade\", \"hold\" or \"stop\", and why."}},
       {}, nullptr, {}},
  };
  for (ApiFunction& fn : f)
    fn.full_name = std::string("bws.") + (fn.module[0] != '\0' ? std::string(fn.module) + "." : "") + fn.name;
  return f;
}

}  // namespace

const std::vector<ApiModule>& api_modules() {
  static const std::vector<ApiModule> modules = {
      {"clock", "The session clock."},
      {"session", "The session the protocol runs in."},
      {"subject", "The subject on the treadmill."},
      {"imu", "The inertial sensors."},
      {"kinematics", "Joint angles and gait cycles."},
      {"estimator", "The CoM-height estimator."},
      {"lift", "The body-weight-support lift; every request passes the safety envelope."},
      {"treadmill", "The treadmill; every request passes the safety envelope."},
      {"capture", "Marks, notes and segments in the session capture."},
      {"protocol", "Protocol structure and log."},
      {"wait", "Waiting: these yield to the session, so use them only in the protocol's own flow (its main chunk and the functions it calls), not in a callback or inside a coroutine of the script's."},
  };
  return modules;
}

const std::vector<ApiFunction>& api_functions() {
  static const std::vector<ApiFunction> functions = build_functions();
  return functions;
}

const std::vector<ApiType>& api_types() {
  static const std::vector<ApiType> types = {
      {"bws.SessionInfo", "The running session.",
       {{"session_dir", "string", "", "The session folder."},
        {"protocol", "string", "", "The protocol file's name."},
        {"seed", "integer", "", "The session seed (math.random is seeded from it)."},
        {"simulated", "boolean", "", "True for a simulated session."},
        {"clinic", "boolean", "", "True in clinic mode (approved protocols only)."}}},
      {"bws.SubjectInfo", "The subject.",
       {{"pseudonym", "string", "", "The subject's pseudonym."},
        {"height_m", "number", "m", "Body height."},
        {"leg_length_m", "number", "m", "Leg length."},
        {"mass_kg", "number", "kg", "Body mass."},
        {"paretic_side", "string", "", "\"right\", \"left\" or \"none\"."},
        {"lovett", "string", "", "Lovett grade (\"III\", \"IV\", ...), \"\" for a healthy subject."}}},
      {"bws.ImuStatus", "One IMU.",
       {{"segment", "string", "", "The segment it is mounted on."},
        {"healthy", "boolean", "", "Fresh samples within the configured staleness."},
        {"rate_hz", "number", "Hz", "Sample rate over the last second."},
        {"age_s", "number", "s", "Time since the last sample."},
        {"quaternion", "number[]", "", "Latest orientation {x, y, z, w}."}}},
      {"bws.JointAngles", "Latest joint angles, anatomical signs.",
       {{"hip_flexion_r", "number", "deg", "Right hip flexion."},
        {"hip_flexion_l", "number", "deg", "Left hip flexion."},
        {"knee_flexion_r", "number", "deg", "Right knee flexion."},
        {"knee_flexion_l", "number", "deg", "Left knee flexion."},
        {"hip_abduction_r", "number", "deg", "Right hip abduction."},
        {"hip_abduction_l", "number", "deg", "Left hip abduction."},
        {"hip_rotation_r", "number", "deg", "Right hip rotation."},
        {"hip_rotation_l", "number", "deg", "Left hip rotation."},
        {"valid", "boolean", "", "False until the calibration is done."}}},
      {"bws.PredictionInfo", "A CoM-height prediction for the next cycle.",
       {{"valid", "boolean", "", "False until the first prediction."},
        {"cycle_index", "integer", "", "The cycle it was made from (-1: none)."},
        {"duration_s", "number", "s", "Predicted cycle duration."},
        {"latency_ms", "number", "ms", "Inference latency."},
        {"com_height_m", "number[]", "m", "100 points over the cycle."}}},
      {"bws.LiftStatus", "The lift.",
       {{"mode", "string", "", "\"constant\", \"vcha\", \"blend\", \"hold\", \"idle\", ..."},
        {"support_ratio", "number", "1", "Support ratio in effect."},
        {"beta", "number", "1", "Blend ratio in effect."},
        {"height_offset_m", "number", "m", "Height offset in effect."},
        {"position_m", "number", "m", "Lift position."},
        {"force_n", "number", "N", "Harness force."},
        {"safety_state", "string", "", "\"normal\", \"degrade\", \"hold\" or \"stop\"."},
        {"safety_cause", "string", "", "Why, when not normal."}}},
      {"bws.Gains", "Controller gains that may be tuned live (allowed ranges: docs/console.md).",
       {{"admittance_bandwidth", "number", "rad/s", "Admittance bandwidth w_n (M = k / w_n^2).", true},
        {"admittance_damping", "number", "1", "Admittance damping ratio zeta (D = 2 zeta k / w_n).", true},
        {"tracking_gain", "number", "1/s", "K_t: how fast the admittance follows the lift near beta = 1.", true},
        {"beta_rate", "number", "1/s", "Largest rate of change of beta.", true},
        {"ratio_rate", "number", "1/s", "Largest rate of change of the support ratio.", true},
        {"prediction_feedforward", "number", "1",
         "Share of the predicted CoM velocity constant BWS moves with: 0 = the classic force control, 1 = all "
         "(docs/motion.md).", true}}},
      {"bws.CycleEvent", "One finished gait cycle.",
       {{"index", "integer", "", "That side's cycle index."},
        {"side", "string", "", "\"right\" or \"left\"."},
        {"paretic", "boolean", "", "True for the paretic leg."},
        {"start_s", "number", "s", "Start on the session clock."},
        {"end_s", "number", "s", "End on the session clock."},
        {"duration_s", "number", "s", "Cycle duration."},
        {"stance_pct", "number", "%", "Stance share of the cycle."},
        {"swing_pct", "number", "%", "Swing share of the cycle."},
        {"hip_rom_deg", "number", "deg", "Hip flexion range of motion."},
        {"knee_rom_deg", "number", "deg", "Knee flexion range of motion."},
        {"speed_mps", "number", "m/s", "Belt speed during the cycle."},
        {"stance_symmetry_pct", "number", "%",
         "100 |a - b| / (0.5 (a + b)) of the two sides' stance %; nil until both sides have a cycle.", true}}},
  };
  return types;
}

const ApiType& api_type(const std::string& name) {
  for (const ApiType& t : api_types())
    if (name == t.name) return t;
  throw Error("lua api: unknown type '" + name + "'");
}

void push_api(lua_State* L, ScriptHost* host) {
  lua_createtable(L, 0, 16);
  const int bws = lua_gettop(L);
  for (const ApiModule& m : api_modules()) {
    lua_newtable(L);
    lua_setfield(L, bws, m.name);
  }
  for (const ApiFunction& fn : api_functions()) {
    if (fn.impl == nullptr) continue;
    if (fn.module[0] != '\0') {
      lua_getfield(L, bws, fn.module);
    } else {
      lua_pushvalue(L, bws);
    }
    lua_pushlightuserdata(L, host);
    lua_pushlightuserdata(L, const_cast<ApiFunction*>(&fn));
    lua_pushcclosure(L, fn.impl, 2);
    lua_setfield(L, -2, fn.name);
    lua_pop(L, 1);
  }
}

void push_cycle_event(lua_State* L, const CycleEvent& ev) {
  lua_createtable(L, 0, 12);
  set_integer(L, "index", ev.index);
  set_string(L, "side", ev.side);
  set_bool(L, "paretic", ev.paretic);
  set_number(L, "start_s", ev.start_s);
  set_number(L, "end_s", ev.end_s);
  set_number(L, "duration_s", ev.duration_s);
  set_number(L, "stance_pct", ev.stance_pct);
  set_number(L, "swing_pct", ev.swing_pct);
  set_number(L, "hip_rom_deg", ev.hip_rom_deg);
  set_number(L, "knee_rom_deg", ev.knee_rom_deg);
  set_number(L, "speed_mps", ev.speed_mps);
  if (!std::isnan(ev.stance_symmetry_pct)) set_number(L, "stance_symmetry_pct", ev.stance_symmetry_pct);
}

}  // namespace bws::lua
