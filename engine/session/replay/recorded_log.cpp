#include "session/replay/recorded_log.hpp"

#include <algorithm>

namespace bws::replay {

RecordedLog::RecordedLog(const std::string& path, Streams streams) : reader_(path), streams_(streams) {}

bool RecordedLog::in_step(const capture::RawEvent& ev, int64_t utime) {
  int64_t offset = 0;
  const bool representable = !__builtin_sub_overflow(ev.timestamp, utime, &offset);
  auto close = [](int64_t a, int64_t b) {
    int64_t d = 0;
    return !__builtin_sub_overflow(a, b, &d) && d <= kMaxClockStepUs && d >= -kMaxClockStepUs;
  };
  if (representable && (!anchored_ || close(offset, anchor_us_))) {
    anchored_ = true;
    anchor_us_ = offset;
    rejected_run_ = 0;
    return true;
  }
  if (representable) {
    rejected_run_ = rejected_run_ > 0 && close(offset, rejected_offset_us_) ? rejected_run_ + 1 : 1;
    rejected_offset_us_ = offset;
    if (rejected_run_ >= kRebaseAfter) {  // the log's clock moved, not this event's
      anchor_us_ = offset;
      rejected_run_ = 0;
      ++rebased_;
    }
  } else {
    rejected_run_ = 0;
  }
  if (out_of_step_++ == 0)
    first_out_of_step_ = std::string(ev.channel) + " event " + std::to_string(ev.eventnum) + " at byte offset " +
                         std::to_string(ev.offset) + ": utime " + std::to_string(utime) + " us, log timestamp " +
                         std::to_string(ev.timestamp) + " us";
  return false;
}

template <class Msg>
void RecordedLog::queue(std::deque<Msg>& q, const Msg& m, int64_t& last_utime, const capture::RawEvent& ev) {
  if (!in_step(ev, m.utime)) return;
  if (m.utime < last_utime) {
    ++out_of_order_;
    return;
  }
  last_utime = m.utime;
  read_until_us_ = std::max(read_until_us_, m.utime);
  q.push_back(m);
}

void RecordedLog::fill_until(int64_t t_us) {
  capture::RawEvent ev;
  while (!eof_ && read_until_us_ <= t_us + kLookaheadUs) {
    if (!reader_.next(ev)) {
      eof_ = true;
      last_offset_ = static_cast<int64_t>(reader_.size());
      break;
    }
    last_offset_ = ev.offset;
    switch (ev.channel_index) {
      case channel_of<imu_sample_t>::index:
        if (reader_.decode(ev, msgs_.BWS_IMU)) queue(imu, msgs_.BWS_IMU, last_utime_[0], ev);
        break;
      case channel_of<truth_t>::index:
        if (reader_.decode(ev, msgs_.BWS_TRUTH)) queue(truth, msgs_.BWS_TRUTH, last_utime_[1], ev);
        break;
      case channel_of<foot_contact_t>::index:
        if (reader_.decode(ev, msgs_.BWS_FOOT)) queue(foot, msgs_.BWS_FOOT, last_utime_[2], ev);
        break;
      case channel_of<lift_state_t>::index:
        if (streams_.lift && reader_.decode(ev, msgs_.BWS_LIFT_STATE)) queue(lift_state, msgs_.BWS_LIFT_STATE, last_utime_[3], ev);
        break;
      case channel_of<lift_command_t>::index:
        if (streams_.requests && reader_.decode(ev, msgs_.BWS_LIFT_CMD)) queue(lift_command, msgs_.BWS_LIFT_CMD, last_utime_[4], ev);
        break;
      case channel_of<harness_force_t>::index:
        if (streams_.lift && reader_.decode(ev, msgs_.BWS_FORCE)) queue(force, msgs_.BWS_FORCE, last_utime_[5], ev);
        break;
      case channel_of<treadmill_t>::index:
        if (reader_.decode(ev, msgs_.BWS_TREADMILL)) queue(treadmill, msgs_.BWS_TREADMILL, last_utime_[6], ev);
        break;
      case channel_of<protocol_event_t>::index:
        if (streams_.requests && reader_.decode(ev, msgs_.BWS_PROTOCOL)) queue(protocol, msgs_.BWS_PROTOCOL, last_utime_[7], ev);
        break;
      case channel_of<session_request_t>::index:
        if (streams_.requests && reader_.decode(ev, msgs_.BWS_REQUEST)) queue(request, msgs_.BWS_REQUEST, last_utime_[8], ev);
        break;
      case channel_of<controller_gains_t>::index:
        // Always: the first sets the replay up (replay.cpp); the recorded
        // requests re-apply later changes. A handful per session.
        if (reader_.decode(ev, msgs_.BWS_GAINS)) queue(gains, msgs_.BWS_GAINS, last_utime_[9], ev);
        break;
      default:
        // Outputs of the recorded engine (joints, cycles, predictions, safety)
        // are recomputed, not replayed; unknown channels are someone else's.
        ++ignored_;
        break;
    }
  }
}

std::vector<std::string> RecordedLog::issues() const {
  std::vector<std::string> out;
  for (const auto& i : reader_.issues()) out.push_back(i.text);
  if (out_of_order_ > 0)
    out.push_back(path() + ": " + std::to_string(out_of_order_) +
                  " messages whose utime went back on their channel were dropped");
  if (out_of_step_ > 0)
    out.push_back(path() + ": " + std::to_string(out_of_step_) +
                  " messages whose utime was out of step with their log timestamp were dropped as damaged (first: " +
                  first_out_of_step_ + ")" +
                  (rebased_ > 0 ? "; the log's clock moved " + std::to_string(rebased_) + " time(s) and was followed" : ""));
  return out;
}

}  // namespace bws::replay
