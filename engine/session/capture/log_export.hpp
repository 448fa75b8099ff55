#pragma once
// Exports re-generated from the event log itself (never copied from csv/), so
// they also work for logs recorded by lcm-logger and prove the log holds what
// the session's own files say (`bws export`, docs/capture.md).
//
// Inputs : an LCM event log (LogReader: damage is skipped and reported).
// Outputs: CSV: one file per bws channel, the same writers (bws/csv.hpp, units
//          in the header) as the session writer, so an intact session exports
//          its own csv/ byte for byte. MOT: the BWS_JOINTS angles as an
//          OpenSim motion file; only samples with both sides valid are rows.
// Errors : bws::Error naming the file that cannot be written or read; log
//          damage and undecodable events are returned as issues.

#include <cstdint>
#include <string>
#include <vector>

namespace bws {
namespace capture {

struct ExportResult {
  std::vector<std::string> issues;  // LogReader issues (damage, decode failures)
  std::vector<std::string> notes;   // unknown channels (not exported)
  std::vector<std::string> files;   // written, in channel order
  int64_t rows = 0;                 // data rows written, all files
  int64_t skipped_rows = 0;         // MOT: BWS_JOINTS samples not valid on both sides
};

// out_dir/<CHANNEL>.csv for every bws channel with events; out_dir is created.
ExportResult export_csv(const std::string& log_path, const std::string& out_dir);

// The .mot columns after "time" (13 columns in all), side r = index 0.
const std::vector<std::string>& mot_columns();

// out_file: OpenSim .mot ("name" line = `name`), time = utime / 1e6 [s].
ExportResult export_mot(const std::string& log_path, const std::string& out_file, const std::string& name);

}  // namespace capture
}  // namespace bws
