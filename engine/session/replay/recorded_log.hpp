#pragma once
// RecordedLog: a recorded event log read forward in session time, for replay.
//
// Inputs : an LCM event log (a bws session's events.lcmlog, or a file that
//          lcm-logger wrote from a live session), read with capture::LogReader.
// Outputs: per channel that replay uses, a queue of decoded messages in the
//          order of their own utime (the session clock; lcm-logger's event
//          timestamps are wall time and are not used). fill_until(t) reads
//          ahead until every message with utime <= t is queued, so consumers
//          pop what is due; memory stays bounded by the look-ahead, not by
//          the length of the session.
// Errors : the file cannot be opened -> bws::Error naming it. Damage inside
//          the log becomes issues() (byte offsets), and replay goes on with
//          the events that survive; messages whose utime goes backwards on
//          their channel are dropped and counted (a merged or damaged log),
//          and so are messages whose utime is out of step with their event's
//          log timestamp (below: a damaged payload clock, which would
//          otherwise carry the replayed session to that time).

#include "bws/controller_gains_t.hpp"
#include "bws/foot_contact_t.hpp"
#include "bws/harness_force_t.hpp"
#include "bws/imu_sample_t.hpp"
#include "bws/lift_command_t.hpp"
#include "bws/lift_state_t.hpp"
#include "bws/protocol_event_t.hpp"
#include "bws/session_request_t.hpp"
#include "bws/treadmill_t.hpp"
#include "bws/truth_t.hpp"
#include "session/capture/log_reader.hpp"

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace bws::replay {

class RecordedLog {
 public:
  // Events this far past the requested time are read before fill_until
  // returns: the writer interleaves channels within one sample period, so a
  // few periods of look-ahead catch every message that belongs at or before t.
  static constexpr int64_t kLookaheadUs = 200000;

  // Which streams the replay consumes; the others are not queued (they
  // would only pile up).
  struct Streams {
    bool lift = true;      // BWS_LIFT_STATE, BWS_FORCE (a recorded plant reads them)
    bool requests = true;  // BWS_REQUEST, BWS_LIFT_CMD, BWS_PROTOCOL (the recorded requests replay them)
  };
  RecordedLog(const std::string& path, Streams streams);

  // Queues every message with utime <= t_us (and a little beyond).
  void fill_until(int64_t t_us);
  // True when the file has been read to its end and `queue` is empty.
  template <class Msg>
  bool drained(const std::deque<Msg>& queue) const { return eof_ && queue.empty(); }

  // The latest queued message with utime <= t_us (null if none yet); older
  // ones are discarded. For channels read as a level (the belt) by more than
  // one consumer, each at its own non-decreasing time.
  template <class Msg>
  static const Msg* latest_due(std::deque<Msg>& q, int64_t t_us) {
    while (q.size() >= 2 && q[1].utime <= t_us) q.pop_front();
    return !q.empty() && q.front().utime <= t_us ? &q.front() : nullptr;
  }
  bool eof() const { return eof_; }

  std::deque<imu_sample_t> imu;
  std::deque<truth_t> truth;
  std::deque<foot_contact_t> foot;
  std::deque<lift_state_t> lift_state;
  std::deque<lift_command_t> lift_command;
  std::deque<harness_force_t> force;
  std::deque<treadmill_t> treadmill;
  std::deque<protocol_event_t> protocol;
  std::deque<session_request_t> request;
  std::deque<controller_gains_t> gains;  // BWS_GAINS, queued whatever the streams

  const std::string& path() const { return reader_.path(); }
  // Share of the file read so far, 0..1 (progress).
  double fraction_read() const {
    return reader_.size() ? static_cast<double>(last_offset_) / static_cast<double>(reader_.size()) : 1.0;
  }
  // Damage found so far (LogReader issues) and messages dropped for going
  // back in time or for a clock out of step with their log timestamps.
  std::vector<std::string> issues() const;
  int64_t out_of_order() const { return out_of_order_; }
  int64_t out_of_step() const { return out_of_step_; }

  // A message's utime keeps step with its event's log timestamp: a bws log
  // records each message at its own utime (offset 0), and lcm-logger stamps
  // it with the wall time it arrived, which follows the session (a real-time
  // one, or lcm-logplayer's pace) closely from one event to the next. An
  // event whose offset (timestamp - utime) moved by more than this from the
  // last accepted event's is damage; the events around it keep theirs.
  static constexpr int64_t kMaxClockStepUs = 2'000'000;
  // This many out-of-step events in a row that agree among themselves mean
  // the log's clock itself moved (or its first event was the damaged one):
  // the next event in step with them is accepted and followed.
  static constexpr int kRebaseAfter = 8;
  // Events of channels replay does not use (kept for the record, not replayed).
  int64_t ignored_events() const { return ignored_; }

 private:
  template <class Msg>
  void queue(std::deque<Msg>& q, const Msg& m, int64_t& last_utime, const capture::RawEvent& ev);
  bool in_step(const capture::RawEvent& ev, int64_t utime);

  capture::LogReader reader_;
  Streams streams_;
  capture::AllMessages msgs_;
  bool eof_ = false;
  int64_t read_until_us_ = -1;
  int64_t last_offset_ = 0;  // the largest utime read so far
  int64_t out_of_order_ = 0;
  int64_t ignored_ = 0;
  // in_step: the accepted clock offset, and the run of rejected ones.
  bool anchored_ = false;
  int64_t anchor_us_ = 0;
  int64_t rejected_offset_us_ = 0;
  int rejected_run_ = 0;
  int64_t out_of_step_ = 0;
  int64_t rebased_ = 0;
  std::string first_out_of_step_;
  std::array<int64_t, 10> last_utime_{{-1, -1, -1, -1, -1, -1, -1, -1, -1, -1}};
};

}  // namespace bws::replay
