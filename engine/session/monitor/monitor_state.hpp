#pragma once
// What `bws monitor` knows about a live session, kept apart from LCM so that it
// is testable without a bus (docs/monitor.md).
//
// Inputs:  decoded bws messages (or raw LCM payloads with their channel name),
//          each with its receive time on the monitor's own monotonic clock [s].
// Outputs: render() -- the operator's table; render_line() -- one summary line
//          per refresh for a pipe or a file; to_json() -- one object per refresh.
//
// Read-only by construction: this class only consumes messages; nothing here
// can publish, and the command that feeds it only subscribes.
//
// Two clocks appear: the session clock (the messages' utime) and the receive
// clock (when the monitor got them). Rates and ages -- "is data still
// arriving?" -- are on the receive clock, because that is what an operator
// watching a live session needs; the session clock is shown as the session's
// own time.

#include "bws/com_prediction_t.hpp"
#include "bws/controller_gains_t.hpp"
#include "bws/gait_cycle_t.hpp"
#include "bws/harness_force_t.hpp"
#include "bws/imu_sample_t.hpp"
#include "bws/lift_command_t.hpp"
#include "bws/lift_state_t.hpp"
#include "bws/loop_stats_t.hpp"
#include "bws/protocol_event_t.hpp"
#include "bws/safety_state_t.hpp"
#include "bws/treadmill_t.hpp"

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace bws::monitor {

// Rates are counted over this trailing window of receive time [s].
inline constexpr double kRateWindowS = 1.0;
// An IMU sensor whose last valid (status 0) sample is older than this is
// "stale" even while invalid samples keep arriving: 20 periods at 100 Hz [s].
inline constexpr double kImuStaleAfterS = 0.2;
// A sensor from which nothing at all arrived for this long is "silent" [s].
inline constexpr double kImuSilentAfterS = 0.5;

// LCM's own routing check channel: ignored by feed() (not session traffic).
inline constexpr char kLcmSelfTest[] = "LCM_SELF_TEST";

// How long a channel that has been seen may go without a message before it is
// flagged silent [s]; infinity for channels that only carry events (protocol,
// gait cycles, predictions, plans, requests, safety transitions), which may
// rightly be quiet for minutes, and for channels the monitor does not know.
double silent_after_s(const std::string& channel);

// Names used in the text and JSON (lower case, as the CSV and reports use them).
std::string safety_state_name(int state);  // "normal", "degrade", "hold", "stop"
std::string safety_cause_name(int cause);  // "none", "imu_stale", ... ("cause N" if unknown)
std::string lift_mode_name(int mode);      // "idle", "constant_force", "vcha", ...
std::string drive_state_name(int state);   // "operation_enabled", "fault", ...
std::string sensor_name(int sensor_id);    // "pelvis", "thigh_r", ...
std::string protocol_kind_name(int kind);  // "phase_start", "mark", ...
std::vector<std::string> imu_status_names(int32_t status);    // {"dropped", "nan", ...}; empty = good
std::vector<std::string> force_status_names(int32_t status);  // {"over_range", ...}
std::vector<std::string> limit_names(int32_t limited);        // {"position", "speed", ...}
// printf of one number into a string; a non-finite value prints as "-" so
// that a NaN from a sensor shows as missing instead of as "nan" or garbage widths.
std::string num(double x, const char* fmt = "%.2f");

// The operator's table, drawn from a to_json() object (so the text and the
// JSON never disagree); monitor_render.cpp.
std::string render_table(const nlohmann::json& view);

class MonitorState {
 public:
  static constexpr int kSensors = 5;

  // Decodes one LCM payload received on `channel` and feeds it. A known
  // channel whose payload does not decode as its type is counted as bad (and
  // the last such problem is shown), never thrown: a foreign publisher on the
  // bus must not take the operator's view down. Unknown channels are counted
  // and rated only; LCM_SELF_TEST is ignored. Returns true if the payload was
  // decoded and used.
  bool feed(const std::string& channel, const void* data, size_t size, double recv_s);

  void feed(const safety_state_t& m, double recv_s);
  void feed(const lift_state_t& m, double recv_s);
  void feed(const lift_command_t& m, double recv_s);
  void feed(const harness_force_t& m, double recv_s);
  void feed(const treadmill_t& m, double recv_s);
  void feed(const protocol_event_t& m, double recv_s);
  void feed(const imu_sample_t& m, double recv_s);
  void feed(const gait_cycle_t& m, double recv_s);
  void feed(const com_prediction_t& m, double recv_s);
  void feed(const loop_stats_t& m, double recv_s);
  void feed(const controller_gains_t& m, double recv_s);

  int64_t messages() const { return messages_; }

  // Channels seen and now past their silent_after_s(), in name order.
  std::vector<std::string> silent_channels(double now_s) const;

  nlohmann::json to_json(double now_s) const;
  std::string render(double now_s) const { return render_table(to_json(now_s)); }
  std::string render_line(double now_s) const;

 private:
  struct Channel {
    int64_t count = 0;
    int64_t bad = 0;
    double last_recv_s = 0;
    std::deque<double> recent;  // receive times within the rate window
  };
  struct Sensor {
    std::deque<double> recent, recent_valid;  // receive times within the rate window
    double last_recv_s = -1, last_valid_recv_s = -1;
    int32_t last_status = 0;
    int64_t count = 0;
  };
  struct Transition {
    int64_t utime;
    int from, to, cause;
    std::string text;
  };

  Channel& note(const std::string& channel, double recv_s);
  void clock(int64_t utime);
  nlohmann::json imu_json(int sensor, double now_s) const;
  std::string imu_health(int sensor, double now_s) const;

  int64_t messages_ = 0;
  double last_recv_s_ = 0;
  std::optional<int64_t> session_utime_;
  std::map<std::string, Channel> channels_;
  std::string last_bad_;

  std::optional<safety_state_t> safety_;
  std::optional<Transition> transition_;  // last message whose state differs from previous_state
  int64_t transitions_ = 0;
  std::optional<safety_state_t> note_;  // last same-state message with a cause (e.g. an envelope clip)
  std::optional<lift_state_t> lift_;
  std::optional<lift_command_t> lift_cmd_;
  std::optional<harness_force_t> force_;
  std::optional<treadmill_t> treadmill_;
  std::optional<protocol_event_t> protocol_;
  Sensor sensors_[kSensors];
  std::optional<gait_cycle_t> cycle_[2];  // by side
  std::optional<com_prediction_t> prediction_;
  std::optional<double> prediction_actual_s_;  // duration of the predicted cycle, once it closed
  std::optional<loop_stats_t> loop_;
  std::optional<controller_gains_t> gains_;  // the gains in force (a console tuning shows here)
};

}  // namespace bws::monitor
