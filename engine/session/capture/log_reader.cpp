#include "session/capture/log_reader.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace bws {
namespace capture {

namespace {
constexpr size_t kNone = static_cast<size_t>(-1);
constexpr uint8_t kSyncBytes[4] = {0xED, 0xA1, 0xDA, 0x01};
constexpr size_t kPrefetchAhead = 1024;  // bytes: ~6 typical events

// A fixed 4-byte compare the compiler inlines: this runs on every event, and
// a memcmp call there was 4 % of a replay's session thread.
bool is_sync(const uint8_t* p) {
  return p[0] == kSyncBytes[0] && p[1] == kSyncBytes[1] && p[2] == kSyncBytes[2] && p[3] == kSyncBytes[3];
}

uint32_t be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
uint64_t be64(const uint8_t* p) { return (uint64_t{be32(p)} << 32) | be32(p + 4); }

std::string sys_error(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}
}  // namespace

LogReader::LogReader(const std::string& path) : path_(path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(sys_error("cannot open LCM log", path));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string msg = sys_error("cannot stat LCM log", path);
    ::close(fd);
    throw Error(msg);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error("LCM log " + path + " is not a regular file");
  }
  size_ = static_cast<size_t>(st.st_size);
  if (size_ > 0) {
    void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) {
      const std::string msg = sys_error("cannot map LCM log", path);
      ::close(fd);
      throw Error(msg);
    }
    // One forward pass: let the kernel read ahead aggressively.
    ::madvise(m, size_, MADV_SEQUENTIAL);
    data_ = static_cast<const uint8_t*>(m);
  }
  ::close(fd);  // the mapping keeps the file's pages reachable
}

LogReader::~LogReader() {
  if (data_ != nullptr) ::munmap(const_cast<uint8_t*>(data_), size_);
}

LogReader::Header LogReader::header_at(size_t pos) const {
  const uint8_t* p = data_ + pos;
  Header h{};
  h.sync = be32(p);
  h.eventnum = static_cast<int64_t>(be64(p + 4));
  h.timestamp = static_cast<int64_t>(be64(p + 12));
  h.channel_len = static_cast<int32_t>(be32(p + 20));
  h.data_len = static_cast<int32_t>(be32(p + 24));
  return h;
}

bool LogReader::sane_header(const Header& h) const {
  return h.sync == kSync && h.channel_len > 0 && h.channel_len <= kMaxChannel && h.data_len >= 0 &&
         h.data_len <= kMaxData;
}

// At `pos` the file ends, or the next event's sync word begins (as much of it
// as the file still holds: a truncated tail starts like an event too).
bool LogReader::sync_or_end_at(size_t pos) const {
  if (pos >= size_) return true;
  if (size_ - pos >= 4) return is_sync(data_ + pos);
  return std::memcmp(data_ + pos, kSyncBytes, size_ - pos) == 0;  // a truncated tail
}

// A resynchronisation candidate must look like a whole event: sane header,
// inside the file, a printable channel name, and followed by another event or
// the end of the file. A stray 0xEDA1DA01 in a payload almost never passes all four.
bool LogReader::plausible_at(size_t pos) const {
  if (size_ - pos < static_cast<size_t>(kHeaderSize)) return false;
  const Header h = header_at(pos);
  if (!sane_header(h)) return false;
  const size_t end = pos + kHeaderSize + static_cast<size_t>(h.channel_len) + static_cast<size_t>(h.data_len);
  if (end > size_) return false;
  const uint8_t* c = data_ + pos + kHeaderSize;
  for (int32_t i = 0; i < h.channel_len; ++i) {
    if (c[i] < 0x21 || c[i] > 0x7E) return false;
  }
  return sync_or_end_at(end);
}

size_t LogReader::find_plausible(size_t from) const {
  while (from + 4 <= size_) {
    const void* hit = std::memchr(data_ + from, kSyncBytes[0], size_ - from);
    if (hit == nullptr) return kNone;
    const size_t p = static_cast<size_t>(static_cast<const uint8_t*>(hit) - data_);
    if (p + 4 <= size_ && is_sync(data_ + p) && plausible_at(p)) return p;
    from = p + 1;
  }
  return kNone;
}

bool LogReader::sync_inside(size_t from, size_t to) const {
  for (size_t p = from; p + 4 <= to;) {
    const void* hit = std::memchr(data_ + p, kSyncBytes[0], to - p);
    if (hit == nullptr) return false;
    p = static_cast<size_t>(static_cast<const uint8_t*>(hit) - data_);
    if (p + 4 <= to && is_sync(data_ + p)) return true;
    ++p;
  }
  return false;
}

void LogReader::corrupt(size_t at, size_t resync) {
  if (resync == kNone) {
    skipped_ += static_cast<int64_t>(size_ - at);
    issues_.push_back({static_cast<int64_t>(at), path_ + ": corrupt data at byte offset " + std::to_string(at) +
                                                     ", no event after it (" + std::to_string(size_ - at) +
                                                     " bytes skipped to the end of the file)"});
    return;
  }
  skipped_ += static_cast<int64_t>(resync - at);
  issues_.push_back({static_cast<int64_t>(at), path_ + ": corrupt data at byte offset " + std::to_string(at) +
                                                   ", resynchronised at byte offset " + std::to_string(resync) + " (" +
                                                   std::to_string(resync - at) + " bytes skipped)"});
}

void LogReader::truncated(size_t at) {
  // The event number is the header's when enough of it is there, else the
  // one after the last complete event.
  int64_t num = last_eventnum_ + 1;
  if (size_ - at >= 12) num = static_cast<int64_t>(be64(data_ + at + 4));
  issues_.push_back({static_cast<int64_t>(at), path_ + ": truncated event at byte offset " + std::to_string(at) +
                                                   " (event " + std::to_string(num) + ")"});
}

int LogReader::lookup(std::string_view channel) {
  if (last_index_ >= 0 && channels::kAll[static_cast<size_t>(last_index_)].channel == channel) return last_index_;
  for (size_t i = 0; i < kKnown; ++i) {
    if (channels::kAll[i].channel == channel) return last_index_ = static_cast<int>(i);
  }
  return -1;
}

bool LogReader::skip_corrupt(size_t resync) {
  corrupt(pos_, resync);
  if (resync == kNone) {
    done_ = true;
    return false;
  }
  pos_ = resync;
  return true;
}

bool LogReader::next(RawEvent& ev) {
  while (!done_ && pos_ < size_) {
    const size_t rem = size_ - pos_;
    if (rem < static_cast<size_t>(kHeaderSize)) {
      // A header cut short is a truncated last event if it starts like one.
      if (sync_or_end_at(pos_)) {
        truncated(pos_);
      } else {
        corrupt(pos_, kNone);
      }
      done_ = true;
      break;
    }
    // Events are read in order but found by chasing their lengths, which the
    // hardware prefetcher cannot follow: ask for the memory a few events ahead.
    if (rem > kPrefetchAhead) __builtin_prefetch(data_ + pos_ + kPrefetchAhead);
    const Header h = header_at(pos_);
    if (!sane_header(h)) {
      if (!skip_corrupt(find_plausible(pos_ + 1))) break;
      continue;
    }
    const size_t end = pos_ + kHeaderSize + static_cast<size_t>(h.channel_len) + static_cast<size_t>(h.data_len);
    if (end > size_) {
      // Beyond EOF: the last event cut short, unless whole events follow (then
      // the length itself is corrupt).
      const size_t r = find_plausible(pos_ + 1);
      if (r == kNone) {
        truncated(pos_);
        done_ = true;
        break;
      }
      skip_corrupt(r);
      continue;
    }
    if (!plausible_at(pos_)) {
      // A corrupt length can still look sane. If the event neither ends where
      // the next one starts nor has a printable channel, resync at the first
      // plausible event inside it; garbage right after an intact event is left
      // for the next pass (bad sync there).
      const uint8_t* c = data_ + pos_ + kHeaderSize;
      bool printable = true;
      for (int32_t i = 0; i < h.channel_len; ++i) printable = printable && c[i] >= 0x21 && c[i] <= 0x7E;
      if (!printable || sync_inside(pos_ + 4, end)) {
        const size_t r = find_plausible(pos_ + 1);
        if (!printable || (r != kNone && r < end)) {
          if (!skip_corrupt(r)) break;
          continue;
        }
      }
    }
    ev.offset = static_cast<int64_t>(pos_);
    ev.eventnum = h.eventnum;
    ev.timestamp = h.timestamp;
    ev.channel = std::string_view(reinterpret_cast<const char*>(data_ + pos_ + kHeaderSize),
                                  static_cast<size_t>(h.channel_len));
    ev.data = data_ + pos_ + kHeaderSize + h.channel_len;
    ev.size = h.data_len;
    ev.channel_index = lookup(ev.channel);
    if (ev.channel_index >= 0) {
      ++known_[static_cast<size_t>(ev.channel_index)];
    } else {
      auto it = unknown_.find(ev.channel);
      if (it == unknown_.end()) it = unknown_.emplace(std::string(ev.channel), 0).first;
      ++it->second;
    }
    if (events_++ == 0) first_ts_ = h.timestamp;
    last_ts_ = h.timestamp;
    last_eventnum_ = h.eventnum;
    pos_ = end;
    return true;
  }
  return false;
}

void LogReader::decode_failed(const RawEvent& ev, const char* type_name, const char* why) {
  issues_.push_back({ev.offset, path_ + ": cannot decode " + std::string(ev.channel) + " event " +
                                    std::to_string(ev.eventnum) + " at byte offset " + std::to_string(ev.offset) +
                                    " as " + type_name + " (" + why + ")"});
}

std::vector<std::string> LogReader::notes() const {
  std::vector<std::string> out;
  for (const auto& [name, n] : unknown_) {
    out.push_back("unknown channel '" + name + "' (" + std::to_string(n) + (n == 1 ? " event)" : " events)"));
  }
  return out;
}

}  // namespace capture
}  // namespace bws
