#pragma once
// RecordedRequests: the SessionDriver of a replay without --script. It asks
// the replayed session for what the recorded one was asked, each at its
// recorded time: the lift strategy, support ratio r, blend β, height offset
// and belt speed (BWS_REQUEST), the controller gains (BWS_GAINS: a gains file
// or live tuning), the protocol's phases and messages
// (BWS_PROTOCOL) and its capture segments. The supervisor and envelope of the
// replay then decide again what the lift does.
//
// Logs without BWS_REQUEST (recorded by other tools): the requests are
// inferred from the tracking modes of BWS_LIFT_CMD and the commanded belt
// speed of BWS_TREADMILL, which are answers rather than requests, so the
// replayed lift follows them one sample late and ramps the belt twice.
//
// Ends   : where the recorded session's rest began (the kSessionRestMark
//          mark); the replayed session then rests until the recording ends,
//          as the recorded one did. Logs without the mark: at the recorded
//          session's end (BWS_PROTOCOL KIND_SESSION_END).
// Segments: from the recorded manifest's "segments" when given (names and
//          times exactly), else from the recorded "capture start/stop NAME" marks.

#include "session/replay/recorded_log.hpp"
#include "session/simulation/session_driver.hpp"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace bws::replay {

class RecordedRequests final : public session::SessionDriver {
 public:
  RecordedRequests(RecordedLog& log, const nlohmann::json& recorded_segments);

  void start(session::SessionControl&) override {}
  void on_sample(session::SessionControl& session) override;
  void on_cycle(session::SessionControl&, const kinematics::GaitCycle&, bool) override {}
  void on_safety(session::SessionControl&, const safety_state_t&) override {}
  bool finished() const override { return finished_; }
  void end(session::SessionControl&, const std::string&) override {}
  bool ends_with_source() const override { return true; }
  int64_t last_tick_us() const override { return last_tick_us_; }

 private:
  struct Segment {
    std::string name;
    int64_t start_us, end_us;
  };
  void apply_request(session::LiftSession& lift, const session_request_t& r);
  void apply_gains(session::LiftSession& lift, const controller_gains_t& g);
  void infer_from_command(session::LiftSession& lift, const lift_command_t& cmd);
  void replay_protocol(session::SessionControl& session, const protocol_event_t& e);
  void stop_segment_if_due(session::SessionControl& session, int64_t now_us);
  void start_segment_if_due(session::SessionControl& session, int64_t now_us);

  RecordedLog& log_;
  std::vector<Segment> segments_;  // from the manifest; empty: from the marks
  bool segments_from_manifest_ = false;
  size_t next_segment_ = 0;
  bool in_segment_ = false;
  bool have_requests_ = false;  // the log records BWS_REQUEST (its first comes at the start)
  int8_t mode_ = -1;
  double beta_ = -1.0, support_ratio_ = -1.0, belt_mps_ = -1.0;
  bool finished_ = false;
  int64_t last_tick_us_ = -1;  // the recorded KIND_SESSION_END's time, once read
};

}  // namespace bws::replay
