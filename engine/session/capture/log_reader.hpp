#pragma once
// LogReader: reads an LCM event log (events.lcmlog, or any lcm-logger file)
// robustly, without lcm::LogFile, so that damage is reported precisely and
// reading goes on where it can.
//
// Format (all integers big-endian), one record per event:
//   uint32 sync 0xEDA1DA01 | int64 event number | int64 timestamp [us]
//   int32 channel length | int32 data length | channel bytes | data bytes
//
// Inputs : a file path; the file is mapped read-only (a snapshot of its size
//          at open: a log still being written is read up to that point).
// Outputs: events in file order through next(), each a view into the mapping
//          (no copy, no allocation per event); counts per channel; issues().
// Errors : the file cannot be opened or mapped -> bws::Error naming it.
//          Damage inside the file is never thrown: it becomes an Issue and
//          reading continues (docs/capture.md, "Damaged logs"):
//   - a last event cut short: "FILE: truncated event at byte offset N (event M)"
//     and reading stops; every complete event before it has been delivered.
//   - a bad sync word, absurd lengths (channel > 255 bytes, data > 64 MiB) or
//     lengths beyond EOF with more plausible events after them: the reader
//     scans forward to the next sync word that starts a plausible event:
//     "FILE: corrupt data at byte offset N, resynchronised at byte offset M (K bytes skipped)"
//   - a known channel whose payload does not decode (decode()):
//     "FILE: cannot decode CHANNEL event E at byte offset N as TYPE"
// Unknown channels are delivered like any other event (channel_index -1) and
// counted; they are notes, not issues.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "bws/channels.hpp"

namespace bws {
namespace capture {

struct Issue {
  int64_t offset = 0;  // byte offset in the file where the problem starts
  std::string text;    // full one-line message, starting with the file path
};

struct RawEvent {
  int64_t offset = 0;     // byte offset of the sync word
  int64_t eventnum = 0;   // as written in the header
  int64_t timestamp = 0;  // [us]; bws sessions: session utime
  std::string_view channel;
  const uint8_t* data = nullptr;
  int32_t size = 0;
  int channel_index = -1;  // position in channels::kAll, -1 = unknown channel
};

class LogReader {
 public:
  static constexpr int32_t kMaxChannel = 255;               // LCM names are far shorter
  static constexpr int32_t kMaxData = 64 * 1024 * 1024;     // larger = corrupt length
  static constexpr int kHeaderSize = 28;
  static constexpr uint32_t kSync = 0xEDA1DA01u;
  static constexpr size_t kKnown = channels::kAll.size();

  explicit LogReader(const std::string& path);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  // The next complete event, in file order; false at the end of the usable data.
  bool next(RawEvent& ev);

  // Decodes a known-channel event into msg (the type must be that channel's
  // type). False, and an Issue, if the payload does not decode exactly.
  template <class Msg>
  bool decode(const RawEvent& ev, Msg& msg);

  // Decodes a known-channel event into its member of `msgs` and calls fn(msg)
  // with it. False (and an Issue) if it does not decode; false for unknown channels.
  template <class Msgs, class F>
  bool visit(const RawEvent& ev, Msgs& msgs, F&& fn);

  const std::string& path() const { return path_; }
  size_t size() const { return size_; }
  const std::vector<Issue>& issues() const { return issues_; }
  // Events delivered so far: in total, per known channel (channels::kAll order),
  // per unknown channel name.
  int64_t events() const { return events_; }
  int64_t count(int channel_index) const { return known_[static_cast<size_t>(channel_index)]; }
  const std::map<std::string, int64_t, std::less<>>& unknown() const { return unknown_; }
  // "unknown channel 'FOO' (12 events)", one per unknown channel name.
  std::vector<std::string> notes() const;
  int64_t first_timestamp() const { return first_ts_; }  // of the events delivered; -1 before the first
  int64_t last_timestamp() const { return last_ts_; }
  int64_t bytes_skipped() const { return skipped_; }

 private:
  struct Header {
    uint32_t sync;
    int64_t eventnum, timestamp;
    int32_t channel_len, data_len;
  };
  Header header_at(size_t pos) const;
  bool sane_header(const Header& h) const;
  bool plausible_at(size_t pos) const;
  bool sync_or_end_at(size_t pos) const;
  size_t find_plausible(size_t from) const;
  bool sync_inside(size_t from, size_t to) const;
  void corrupt(size_t at, size_t resync);
  // Reports the damage at pos_ and moves on to `resync`; false (reading ends)
  // when no plausible event follows (resync == npos).
  bool skip_corrupt(size_t resync);
  void truncated(size_t at);
  int lookup(std::string_view channel);
  void decode_failed(const RawEvent& ev, const char* type_name, const char* why);

  std::string path_;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
  size_t pos_ = 0;
  bool done_ = false;
  std::vector<Issue> issues_;
  std::array<int64_t, kKnown> known_{};
  std::map<std::string, int64_t, std::less<>> unknown_;  // transparent: find(string_view)
  int64_t events_ = 0;
  int64_t first_ts_ = -1, last_ts_ = -1;
  int64_t last_eventnum_ = -1;
  int64_t skipped_ = 0;
  int last_index_ = -1;  // channels repeat: try the previous match first
};

// One instance of every channel's message type, reused from event to event.
struct AllMessages {
#define BWS_CAPTURE_MEMBER(ch, type) type ch;
  BWS_FOR_EACH_CHANNEL(BWS_CAPTURE_MEMBER)
#undef BWS_CAPTURE_MEMBER
};

template <class Msgs, class F>
bool LogReader::visit(const RawEvent& ev, Msgs& msgs, F&& fn) {
  switch (ev.channel_index) {
#define BWS_CAPTURE_CASE(ch, type)        \
  case channel_of<type>::index:           \
    if (!decode(ev, msgs.ch)) return false; \
    fn(msgs.ch);                          \
    return true;
    BWS_FOR_EACH_CHANNEL(BWS_CAPTURE_CASE)
#undef BWS_CAPTURE_CASE
    default:
      return false;
  }
}

template <class Msg>
bool LogReader::decode(const RawEvent& ev, Msg& msg) {
  const int n = msg.decode(ev.data, 0, ev.size);
  if (n < 0) {
    decode_failed(ev, Msg::getTypeName(), "fingerprint or length mismatch");
    return false;
  }
  if (n != ev.size) {
    decode_failed(ev, Msg::getTypeName(), "trailing bytes after the message");
    return false;
  }
  return true;
}

}  // namespace capture
}  // namespace bws
