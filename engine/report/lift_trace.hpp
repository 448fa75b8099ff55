#pragma once
// The lift trajectory against the CoM prediction, read back from a session log
// for the report's "lift" figures (docs/report.md).
//
// Inputs : events.lcmlog (capture::LogReader), windows of session time (one
//          per VCHA or blend condition: a representative 10 s in its middle).
// Outputs: per window, decimated traces of BWS_LIFT_STATE position_m
//          (measured), BWS_LIFT_CMD position_m (commanded) and the predicted
//          CoM height from BWS_COM_PREDICTION (height_norm x body height) laid
//          out over the predicted cycle. A predicted cycle starts where the
//          cycle before it ended (BWS_GAIT_CYCLE end_s of index - 1 on the
//          predicting side), as the lift loop does; without that cycle in the
//          log, at the prediction's own utime.
// Errors : bws::Error when the log cannot be opened (LogReader's message).
//          Log damage does not throw: each issue becomes one line of `issues`.
//
// Decimation keeps, per series, the first recorded sample at or after each
// point of a uniform grid (rate_hz): no averaging, so every plotted value is
// a recorded one, and a 10 s window stays a few hundred points per series.

#include <string>
#include <vector>

#include "analysis/session_analysis.hpp"

namespace bws::report {

struct TraceWindow {
  std::string condition;
  double start_s = 0.0, end_s = 0.0;
};

struct LiftTrace {
  std::string condition;
  double start_s = 0.0, end_s = 0.0;
  std::vector<double> measured_t_s, measured_m;
  std::vector<double> commanded_t_s, commanded_m;
  // Predicted CoM height [m] (not yet offset; see offset_m), NaN between
  // predicted cycles that do not join up.
  std::vector<double> predicted_t_s, predicted_m;
  // mean(commanded) - mean(predicted) over the window: the harness length
  // between CoM and attachment point, added to the prediction for display so
  // the shapes can be compared on one axis. NaN without both.
  double offset_m = analysis::kNaN;
  int predictions = 0;  // predicted cycles overlapping the window
};

struct LiftTraces {
  std::vector<LiftTrace> traces;  // one per window, same order
  std::vector<std::string> issues;
};

// Windows of `length_s` centred in each condition whose strategy is "vcha" or
// "blend" (the whole condition when shorter).
std::vector<TraceWindow> representative_windows(const analysis::SessionAnalysis& analysis, double length_s = 10.0);

LiftTraces read_lift_traces(const std::string& log_path, const std::vector<TraceWindow>& windows,
                            double rate_hz = 50.0);

}  // namespace bws::report
