#pragma once
// HTML reports of a session analysis or a comparison (`bws report`, docs/report.md).
//
// Inputs : analysis::SessionAnalysis (engine/analysis) and, when its session
//          folder is still there, that folder's manifest.json (software and
//          model) and events.lcmlog (lift trajectory against the prediction);
//          or an analysis::Comparison.
// Outputs: one self-contained HTML document as a string (inline CSS and SVG,
//          no scripts, no external resources). Same input -> same bytes.
// Errors : bws::Error when the log exists but cannot be opened. A missing
//          session folder or log is not an error: the report says what it
//          could not show.

#include <string>
#include <vector>

#include "analysis/compare.hpp"
#include "analysis/session_analysis.hpp"
#include "report/lift_trace.hpp"

namespace bws::report {

// What the report adds from the session folder beyond the analysis.
struct SessionContext {
  std::string software;   // manifest software name and version, "" when unknown
  std::string model;      // estimation model id, "" when none
  LiftTraces lift;        // one trace per VCHA/blend condition window
  std::vector<std::string> notes;  // what could not be read, one line each
};

// Reads `analysis.session_dir`/manifest.json and events.lcmlog when present.
SessionContext read_session_context(const analysis::SessionAnalysis& analysis);

std::string render_session(const analysis::SessionAnalysis& analysis, const SessionContext& context);
std::string render_comparison(const analysis::Comparison& comparison);

}  // namespace bws::report
