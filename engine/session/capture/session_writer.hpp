#pragma once
// SessionWriter: records one session into its own folder.
//
//   <out_dir>/<session-id>/
//     events.lcmlog        every published message, standard LCM event log
//                          (lcm-logplayer / lcm::LogFile / tools/python/bwslog read it);
//                          event timestamps are the session clock utime, so the
//                          same inputs give the same bytes
//     csv/<CHANNEL>.csv    one row per message (generated bws/csv.hpp writers);
//                          absent when SessionOptions::write_csv is false
//     manifest.json        parameters, seed, software version, start/end/outcome,
//                          per-channel counts; replaced atomically
//
// Inputs : messages via publish(), in non-decreasing utime order.
// Outputs: the folder above. Data reaches the kernel at least every
//          flush_interval_us of session time or flush_max_events events, so a
//          crash or kill -9 leaves files readable up to the last flush.
// Errors : bws::Error naming the path (folder exists, cannot be created, write
//          failed e.g. disk full). Whatever was flushed stays on disk; after a
//          write error every further call throws the first error again.
//
// This is the capture sink, not real-time code: it formats CSV and writes
// files. The control loop hands messages to it through its ring/publisher thread.

#include <lcm/eventlog.h>

#include <array>
#include <cstdint>
#include <ctime>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bws/channels.hpp"
#include "bws/texts.hpp"
#include "bws/csv.hpp"
#include "core/error.hpp"

namespace bws {
namespace capture {

struct SessionOptions {
  std::string out_dir = "sessions";  // DIR: created (with parents) if missing
  std::string kind = "sim";          // session id prefix
  uint64_t seed = 0;
  std::time_t start_utc = 0;         // injected wall clock: names the folder, manifest "start_utc"
  nlohmann::json parameters = nlohmann::json::object();  // copied into the manifest
  std::string software_version;      // empty: the build's version (BWS_SOFTWARE_VERSION)
  // Session time between flushes [us]. Half the 100 ms capture bound: the
  // other half is for the publisher thread, which reaches an event up to a
  // few ms (more on a loaded machine, or while it waits in fsync) after the
  // control loop pushed it (docs/capture.md, "Crash safety").
  int64_t flush_interval_us = 50000;
  int flush_max_events = 1000;          // ... or this many events, whichever first
  // A folder of the same name (same kind, second and seed) exists: false
  // refuses; true takes the next free "<id>-2", "<id>-3", ... (interactive
  // runs started twice in one second). Existing folders are never reused.
  bool new_name_if_taken = false;
  bool fsync_on_flush = true;           // also push flushed data to the device
  // ... but fsync periodic flushes at most this often, wall time. Periodic
  // fsyncs run on the writer's own sync thread: the thread that publishes
  // never waits on the device (1-12 ms per flush measured on a busy disk,
  // during which nothing new would reach the kernel). flush() and finish()
  // fsync before they return.
  int64_t sync_interval_ns = 50000000;
  // Disk space held back (a file in the session folder, released before the
  // final manifest is written) so that a full disk still gets a final manifest
  // naming the error. 0: none.
  int64_t manifest_reserve_bytes = 16 * 1024;  // a final lift-session manifest is ~5 kB
  // false: no csv/ folder (`bws replay --no-csv`). The log is the record; the
  // CSV files are a pure function of it, and `bws export SESSION --csv` makes
  // them later byte for byte. Formatting them is most of a batch replay's
  // publisher thread (shortest round-trip doubles, ~300 MB for 30 minutes).
  bool write_csv = true;
  // 0: every periodic flush hands each CSV file's new rows to the kernel.
  // N: a file's rows wait there until they make N bytes (flush() and
  // finish() write everything). For batch runs, whose periodic flushes come
  // every second of session time: one CSV file's second is 1-70 kB, and on
  // this kernel (ext4, large folios) a write of 1 MB costs a quarter of the
  // CPU per byte of 10-40 kB ones (docs/replay.md). The log is unaffected.
  std::size_t csv_write_bytes = 0;
};

// The version string compiled into this build ("0.1.0").
const char* software_version();

class SessionWriter {
 public:
  // Creates the folder, the log and a first manifest (outcome "running").
  explicit SessionWriter(const SessionOptions& options);
  // Not finished: flushes and writes the manifest with outcome "aborted". Never throws.
  ~SessionWriter();
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  const std::string& id() const { return id_; }
  const std::string& dir() const { return dir_; }  // "<out_dir>/<id>"
  int64_t event_count() const { return event_count_; }

  // Records msg on `channel` at session time utime [us] (the log event timestamp).
  // A channel carries one message type; utime must not go backwards.
  template <class Msg>
  void publish(const char* channel, const Msg& msg, int64_t utime);
  // Same, on the message's own channel and at its own utime.
  template <class Msg>
  void publish(const Msg& msg) {
    publish(channel_of_v<Msg>, msg, msg.utime);
  }
  // The capture path's form (control::Publisher): msg on its own channel,
  // already LCM-encoded as `bytes` (straight from the MessageRing). The log
  // takes the bytes as they are and the CSV the decoded fields, so nothing is
  // encoded twice and the channel is found by its table index, not its name.
  template <class Msg>
  void publish_encoded(const Msg& msg, const uint8_t* bytes, int size, int64_t utime);

  // Adds or replaces a top-level manifest entry (protocol hash, subject, ...);
  // written at the next manifest write (finish). Reserved keys throw.
  void set_manifest(const std::string& key, nlohmann::json value);

  // Pushes everything written so far to the kernel (and device if fsync_on_flush).
  void flush();
  // Flushes, closes the files and writes the final manifest. Once only.
  void finish(const std::string& outcome, std::time_t end_utc);

 private:
  struct Channel {
    std::string name;
    int64_t type_hash = 0;
    std::string type_name;
    std::string path;
    int fd = -1;
    std::string pending;  // CSV text not yet written; capacity is reused
    int64_t count = 0;
  };

  Channel& channel(const char* name, int64_t type_hash, const char* type_name,
                   void (*write_header)(std::string&));
  void check_time(const Channel& ch, int64_t utime) const;
  Channel& table_channel(size_t index, const char* name, int64_t type_hash, const char* type_name,
                         void (*write_header)(std::string&));
  void record(Channel& ch, int64_t utime, const uint8_t* data, int size);
  // Both publish forms end here: the CSV row from msg, the log event from its encoding.
  template <class Msg>
  void record_message(Channel& ch, const Msg& msg, const uint8_t* bytes, int size, int64_t utime);
  void check_usable() const;
  [[noreturn]] void fail(const std::string& message);
  void write_manifest();
  void write_out(bool sync, bool all_csv);
  void reserve_space();
  void release_space() noexcept;
  static int64_t monotonic_ns();
  void close_files() noexcept;
  void sync_now();

  class Syncer;  // the background fsync thread (session_writer.cpp)
  struct SyncerDeleter {
    void operator()(Syncer* s) const noexcept;
  };

  SessionOptions options_;
  std::string id_;
  std::string dir_;
  std::string log_path_;
  std::string reserve_path_;  // non-empty while the reserve file exists
  struct EventLogCloser {
    void operator()(lcm_eventlog_t* log) const noexcept { lcm_eventlog_destroy(log); }
  };
  std::vector<char> log_buffer_;  // the log FILE's buffer (1 MiB: a write(2) per flush, not per 4 kB); outlives log_
  std::unique_ptr<lcm_eventlog_t, EventLogCloser> log_;  // LCM's own event-log writer
  std::vector<uint8_t> buffer_;  // encode buffer, grown once, reused
  std::vector<std::unique_ptr<Channel>> channels_;
  Channel* last_ = nullptr;  // most channels repeat: skip the lookup
  std::array<Channel*, channels::kAll.size()> by_index_{};  // publish_encoded: channel table index -> channel
  nlohmann::json extra_ = nlohmann::json::object();
  int64_t event_count_ = 0;
  int64_t first_utime_ = -1;
  int64_t last_utime_ = -1;
  int64_t last_flush_utime_ = -1;
  int events_since_flush_ = 0;
  int64_t last_sync_ns_ = 0;
  std::unique_ptr<Syncer, SyncerDeleter> syncer_;  // null without fsync_on_flush; stopped before files close
  bool finished_ = false;
  std::string error_;  // first write error; non-empty = unusable
  std::string outcome_ = "running";
  std::time_t end_utc_ = 0;
  bool has_end_ = false;
};

template <class Msg>
void SessionWriter::publish(const char* channel_name, const Msg& given, int64_t utime) {
  check_usable();
  std::optional<Msg> escaped;  // only for a text holding a NUL (bws/texts.hpp)
  const Msg& msg = texts::encodable(given, escaped);
  Channel& ch = channel(channel_name, Msg::getHash(), Msg::getTypeName(), &csv::Csv<Msg>::header);
  const int size = msg.getEncodedSize();
  if (buffer_.size() < static_cast<size_t>(size)) buffer_.resize(static_cast<size_t>(size));
  const int n = msg.encode(buffer_.data(), 0, size);
  BWS_DEMAND(n == size);
  record_message(ch, msg, buffer_.data(), n, utime);
}

template <class Msg>
void SessionWriter::publish_encoded(const Msg& msg, const uint8_t* bytes, int size, int64_t utime) {
  check_usable();
  constexpr size_t index = channel_of<Msg>::index;
  Channel& ch = by_index_[index] != nullptr
                    ? *by_index_[index]
                    : table_channel(index, channel_of<Msg>::name, Msg::getHash(), Msg::getTypeName(),
                                    &csv::Csv<Msg>::header);
  record_message(ch, msg, bytes, size, utime);
}

template <class Msg>
void SessionWriter::record_message(Channel& ch, const Msg& msg, const uint8_t* bytes, int size, int64_t utime) {
  check_time(ch, utime);
  if (options_.write_csv) csv::Csv<Msg>::row(ch.pending, msg);
  record(ch, utime, bytes, size);
}

}  // namespace capture
}  // namespace bws
