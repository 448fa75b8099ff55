#include "analysis/session_data.hpp"

#include <algorithm>
#include <map>

#include "bws/channels.hpp"
#include "bws/com_prediction_t.hpp"
#include "bws/foot_contact_t.hpp"
#include "bws/gait_cycle_t.hpp"
#include "bws/gait_event_t.hpp"
#include "bws/joint_angles_t.hpp"
#include "bws/lift_command_t.hpp"
#include "bws/safety_state_t.hpp"
#include "bws/treadmill_t.hpp"
#include "bws/truth_t.hpp"
#include "session/capture/log_reader.hpp"

namespace bws::analysis {
namespace {

double seconds(int64_t utime) { return static_cast<double>(utime) * 1e-6; }

// Only the channels the analysis reads are decoded; the 100 Hz IMU stream,
// the biggest part of a log, is passed over.
struct Messages {
  joint_angles_t joints;
  foot_contact_t foot;
  truth_t truth;
  lift_command_t lift;
  treadmill_t belt;
  gait_cycle_t cycle;
  gait_event_t event;
  com_prediction_t prediction;
  safety_state_t safety;
};

}  // namespace

std::string safety_state_name(int state) {
  switch (state) {
    case safety_state_t::STATE_NORMAL: return "normal";
    case safety_state_t::STATE_DEGRADE: return "degrade";
    case safety_state_t::STATE_HOLD: return "hold";
    case safety_state_t::STATE_STOP: return "stop";
    default: return "state " + std::to_string(state);
  }
}

std::string safety_cause_name(int cause) {
  static const char* const kNames[] = {"none",      "imu_stale",      "heartbeat_lost", "drive_fault", "loadcell_range",
                                       "script_error", "console_lost", "envelope",       "operator",    "emcy",
                                       "prediction", "bus_off",        "loadcell_stuck", "capture"};
  if (cause >= 0 && cause < static_cast<int>(std::size(kNames))) return kNames[cause];
  return "cause " + std::to_string(cause);
}

SessionData read_session_log(const std::string& log_path) {
  capture::LogReader reader(log_path);  // throws naming the file
  SessionData d;
  Messages m;
  int safety_state = safety_state_t::STATE_NORMAL;  // a session starts normal
  capture::RawEvent ev;
  while (reader.next(ev)) {
    switch (ev.channel_index) {
      case channel_of<joint_angles_t>::index:
        if (reader.decode(ev, m.joints)) {
          JointSample s;
          s.t_s = seconds(m.joints.utime);
          for (int i = 0; i < 2; ++i) {
            s.hip_flexion_deg[i] = m.joints.hip_deg[i][0];
            s.knee_flexion_deg[i] = m.joints.knee_deg[i][0];
            s.valid[i] = m.joints.valid[i] != 0;
          }
          d.joints.push_back(s);
        }
        break;
      case channel_of<foot_contact_t>::index:
        if (reader.decode(ev, m.foot)) d.foot.push_back({seconds(m.foot.utime), {m.foot.stance[0] != 0, m.foot.stance[1] != 0}});
        break;
      case channel_of<truth_t>::index:
        if (reader.decode(ev, m.truth)) d.truth_com_m.push_back({seconds(m.truth.utime), m.truth.com_height_m});
        break;
      case channel_of<lift_command_t>::index:
        if (reader.decode(ev, m.lift))
          d.lift.push_back({seconds(m.lift.utime), m.lift.mode, m.lift.beta, m.lift.support_ratio});
        break;
      case channel_of<treadmill_t>::index:
        if (reader.decode(ev, m.belt)) d.belt_mps.push_back({seconds(m.belt.utime), m.belt.actual_speed_mps});
        break;
      case channel_of<gait_cycle_t>::index:
        if (reader.decode(ev, m.cycle) && (m.cycle.side == 0 || m.cycle.side == 1)) {
          CycleRecord c;
          c.index = m.cycle.index;
          c.start_s = m.cycle.start_s;
          c.end_s = m.cycle.end_s;
          std::copy(std::begin(m.cycle.hip_flexion_deg), std::end(m.cycle.hip_flexion_deg), c.hip_flexion_deg.begin());
          std::copy(std::begin(m.cycle.knee_flexion_deg), std::end(m.cycle.knee_flexion_deg), c.knee_flexion_deg.begin());
          d.cycles[static_cast<size_t>(m.cycle.side)].push_back(c);
        }
        break;
      case channel_of<gait_event_t>::index:
        if (reader.decode(ev, m.event) && (m.event.side == 0 || m.event.side == 1)) {
          EventTimes& e = d.events[static_cast<size_t>(m.event.side)];
          if (m.event.kind == gait_event_t::KIND_HEEL_STRIKE) e.heel_strike_s.push_back(m.event.t_s);
          if (m.event.kind == gait_event_t::KIND_TOE_OFF) e.toe_off_s.push_back(m.event.t_s);
        }
        break;
      case channel_of<com_prediction_t>::index:
        if (reader.decode(ev, m.prediction)) {
          PredictionRecord p;
          p.side = m.prediction.side;
          p.cycle_index = m.prediction.cycle_index;
          p.duration_s = m.prediction.duration_s;
          p.body_height_m = m.prediction.body_height_m;
          std::copy(std::begin(m.prediction.height_norm), std::end(m.prediction.height_norm), p.height_norm.begin());
          std::copy(std::begin(m.prediction.dt_s), std::end(m.prediction.dt_s), p.dt_s.begin());
          d.predictions.push_back(p);
        }
        break;
      case channel_of<safety_state_t>::index:
        // Published at every transition and periodically: a transition is a
        // change against the last state seen, so a lost event cannot hide one.
        if (reader.decode(ev, m.safety) && m.safety.state != safety_state) {
          d.safety.push_back({seconds(m.safety.utime), safety_state_name(safety_state),
                              safety_state_name(m.safety.state), safety_cause_name(m.safety.cause), m.safety.text});
          safety_state = m.safety.state;
        }
        break;
      default:
        break;
    }
  }
  // A type change makes every event of a channel undecodable: one line per
  // channel (the first, with the count), not one per event.
  std::map<std::string, std::pair<size_t, int>> undecodable;  // channel -> (issue line, count)
  for (const auto& issue : reader.issues()) {
    const auto at = issue.text.find(": cannot decode ");
    if (at == std::string::npos) {
      d.issues.push_back(issue.text);
      continue;
    }
    const size_t from = at + 16;
    const std::string channel = issue.text.substr(from, issue.text.find(' ', from) - from);
    const auto it = undecodable.find(channel);
    if (it == undecodable.end()) {
      undecodable[channel] = {d.issues.size(), 1};
      d.issues.push_back(issue.text);
    } else {
      ++it->second.second;
    }
  }
  for (const auto& [channel, first] : undecodable)
    if (first.second > 1)
      d.issues[first.first] += " (the first of " + std::to_string(first.second) + " undecodable " + channel + " events)";
  // Gait events are published when detected, which is after they happened
  // and not always in event order across kinds.
  for (auto& e : d.events) {
    std::sort(e.heel_strike_s.begin(), e.heel_strike_s.end());
    std::sort(e.toe_off_s.begin(), e.toe_off_s.end());
  }
  for (auto& c : d.cycles)
    std::stable_sort(c.begin(), c.end(), [](const CycleRecord& a, const CycleRecord& b) { return a.start_s < b.start_s; });
  return d;
}

}  // namespace bws::analysis
