#include "session/capture/session_writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <stdio_ext.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <ctime>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>
#include <utility>

#include "core/thread_role.hpp"
#include "session/capture/atomic_file.hpp"
#include "session/capture/session_id.hpp"

#ifndef BWS_SOFTWARE_VERSION
#error "BWS_SOFTWARE_VERSION must be defined by the build"
#endif

namespace bws {
namespace capture {

namespace fs = std::filesystem;

const char* software_version() { return BWS_SOFTWARE_VERSION; }

namespace {
constexpr const char* kLogName = "events.lcmlog";
constexpr const char* kManifestName = "manifest.json";
constexpr const char* kReserveName = "manifest.reserve";

std::string sys_error(const std::string& what, const std::string& path, int err) {
  return what + " " + path + ": " + std::strerror(err);
}

bool reserved_key(const std::string& key) {
  for (const char* k : {"format", "session_id", "kind", "seed", "software", "parameters",
                        "start_utc", "end_utc", "outcome", "files", "channels", "events",
                        "first_utime", "last_utime"}) {
    if (key == k) return true;
  }
  return false;
}
}  // namespace

// fsyncs the session's files when asked, off the publishing thread. Files
// are registered as they are created; the writer stops (joins) it before it
// closes any of them, so an fsync never meets a closed or reused descriptor.
class SessionWriter::Syncer {
 public:
  Syncer() : thread_([this] { run(); }) {}
  ~Syncer() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_one();
    thread_.join();
  }
  void add(int fd, const std::string& path) {
    std::lock_guard<std::mutex> lock(mutex_);
    files_.emplace_back(fd, path);
  }
  void request() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      requested_ = true;
    }
    cv_.notify_one();
  }
  // The first fsync failure ("cannot sync PATH: reason"), or "".
  std::string error() {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
  }

 private:
  void run() {
    yield_to_control(kCapturePriority);  // core/thread_role.hpp: the control thread comes first
    std::unique_lock<std::mutex> lock(mutex_);
    std::vector<std::pair<int, std::string>> files;
    for (;;) {
      cv_.wait(lock, [this] { return requested_ || stop_; });
      if (stop_) return;  // the writer syncs what is left itself (finish, flush)
      requested_ = false;
      files = files_;
      lock.unlock();
      std::string failed;
      for (const auto& [fd, path] : files) {
        if (::fsync(fd) != 0 && failed.empty()) failed = sys_error("cannot sync", path, errno);
      }
      lock.lock();
      if (!failed.empty() && error_.empty()) error_ = failed;
    }
  }

  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::pair<int, std::string>> files_;
  bool requested_ = false, stop_ = false;
  std::string error_;
  std::thread thread_;  // last: starts once the members above exist
};

void SessionWriter::SyncerDeleter::operator()(Syncer* s) const noexcept { delete s; }

SessionWriter::SessionWriter(const SessionOptions& options) : options_(options) {
  if (options_.software_version.empty()) options_.software_version = software_version();
  if (options_.flush_interval_us <= 0 || options_.flush_max_events <= 0) {
    throw Error("session flush interval (" + std::to_string(options_.flush_interval_us) +
                " us) and event bound (" + std::to_string(options_.flush_max_events) +
                ") must be positive");
  }
  if (!options_.parameters.is_object()) throw Error("session parameters must be a JSON object");
  id_ = make_session_id(options_.kind, options_.start_utc, options_.seed);

  std::error_code ec;
  fs::create_directories(options_.out_dir, ec);
  if (ec) {
    throw Error("cannot create session output folder " + options_.out_dir + ": " + ec.message());
  }
  // mkdir, not create_directories: EEXIST refuses (or moves on to the next
  // name), an existing folder is never reused.
  const std::string base_id = id_;
  for (int n = 2;; ++n) {
    dir_ = (fs::path(options_.out_dir) / id_).string();
    if (::mkdir(dir_.c_str(), 0755) == 0) break;
    if (errno != EEXIST) throw Error(sys_error("cannot create session folder", dir_, errno));
    if (!options_.new_name_if_taken || n > 99)
      throw Error("session folder " + dir_ + " already exists; refusing to overwrite it");
    id_ = base_id + "-" + std::to_string(n);
  }
  const std::string csv_dir = dir_ + "/csv";
  if (options_.write_csv && ::mkdir(csv_dir.c_str(), 0755) != 0) {
    throw Error(sys_error("cannot create folder", csv_dir, errno));
  }
  log_path_ = dir_ + "/" + kLogName;
  log_.reset(lcm_eventlog_create(log_path_.c_str(), "w"));
  if (!log_) throw Error(sys_error("cannot create LCM log", log_path_, errno));
  // LCM writes an event as seven small fwrite calls; behind the default 4 kB
  // buffer that was a write(2) every ~20 events. Set before the first write.
  log_buffer_.resize(1 << 20);
  std::setvbuf(log_->f, log_buffer_.data(), _IOFBF, log_buffer_.size());
  // One thread writes the log at a time (the publisher; finish() after it has
  // stopped), so stdio's per-call locking is pure cost: seven lock pairs per event.
  __fsetlocking(log_->f, FSETLOCKING_BYCALLER);
  write_manifest();
  reserve_space();
  if (options_.fsync_on_flush) {
    syncer_.reset(new Syncer());
    syncer_->add(fileno(log_->f), log_path_);
  }
}

void SessionWriter::reserve_space() {
  if (options_.manifest_reserve_bytes <= 0) return;
  const std::string path = dir_ + "/" + kReserveName;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(sys_error("cannot create", path, errno));
  reserve_path_ = path;
  // posix_fallocate allocates blocks (tmpfs, ext4) or, where the file system
  // cannot, writes zeros: either way the space is really taken.
  const int rc = ::posix_fallocate(fd, 0, static_cast<off_t>(options_.manifest_reserve_bytes));
  ::close(fd);
  if (rc != 0) {
    release_space();
    throw Error(sys_error("cannot reserve " + std::to_string(options_.manifest_reserve_bytes) + " bytes in", path, rc));
  }
}

void SessionWriter::release_space() noexcept {
  if (reserve_path_.empty()) return;
  ::unlink(reserve_path_.c_str());
  reserve_path_.clear();
}

SessionWriter::~SessionWriter() {
  if (finished_) return;
  try {
    if (error_.empty()) flush();
  } catch (...) {
    // Keep going: the manifest below still records that the session ended badly.
  }
  close_files();
  release_space();
  outcome_ = error_.empty() ? "aborted" : "error: " + error_;
  try {
    write_manifest();
  } catch (...) {
    // A destructor must not throw; the log and CSV files already on disk stay.
  }
}

void SessionWriter::check_usable() const {
  if (finished_) throw Error("session " + id_ + " is already finished");
  if (!error_.empty()) throw Error("session " + id_ + " failed earlier: " + error_);
}

void SessionWriter::fail(const std::string& message) {
  if (error_.empty()) error_ = message;
  throw Error(message);
}

SessionWriter::Channel& SessionWriter::channel(const char* name, int64_t type_hash,
                                               const char* type_name,
                                               void (*write_header)(std::string&)) {
  Channel* ch = nullptr;
  if (last_ != nullptr && last_->name == name) {
    ch = last_;
  } else {
    for (auto& c : channels_) {
      if (c->name == name) {  // names are unique: the first match is the one
        ch = c.get();
        break;
      }
    }
  }
  if (ch == nullptr) {
    const std::string n = name;
    // The name becomes a file name: keep it to the LCM channel alphabet we use.
    bool ok = !n.empty();
    for (char c : n) ok = ok && ((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_');
    if (!ok) throw Error("channel name '" + n + "' must be upper-case letters, digits and '_'");
    auto fresh = std::make_unique<Channel>();
    fresh->name = n;
    fresh->type_hash = type_hash;
    fresh->type_name = type_name;
    if (options_.write_csv) {
      fresh->path = dir_ + "/csv/" + n + ".csv";
      fresh->fd = ::open(fresh->path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
      if (fresh->fd < 0) fail(sys_error("cannot create", fresh->path, errno));
      if (syncer_) syncer_->add(fresh->fd, fresh->path);
      write_header(fresh->pending);
    }
    channels_.push_back(std::move(fresh));
    ch = channels_.back().get();
  } else if (ch->type_hash != type_hash) {
    throw Error("channel " + ch->name + " carries " + ch->type_name + ", not " + type_name);
  }
  last_ = ch;
  return *ch;
}

SessionWriter::Channel& SessionWriter::table_channel(size_t index, const char* name, int64_t type_hash,
                                                     const char* type_name, void (*write_header)(std::string&)) {
  Channel& ch = channel(name, type_hash, type_name, write_header);
  by_index_[index] = &ch;
  return ch;
}

void SessionWriter::check_time(const Channel& ch, int64_t utime) const {
  if (utime < last_utime_) {
    throw Error("message on " + ch.name + " at utime " + std::to_string(utime) +
                " us is earlier than the previous message (" + std::to_string(last_utime_) +
                " us); session time must not go backwards");
  }
}

void SessionWriter::record(Channel& ch, int64_t utime, const uint8_t* data, int size) {
  lcm_eventlog_event_t event{};
  event.timestamp = utime;  // session clock, never wall clock: logs are reproducible
  event.channellen = static_cast<int32_t>(ch.name.size());
  event.channel = ch.name.data();
  event.datalen = size;
  event.data = const_cast<uint8_t*>(data);  // LCM's C struct is not const-correct; it only reads
  if (lcm_eventlog_write_event(log_.get(), &event) != 0) fail(sys_error("cannot write", log_path_, errno));
  ++ch.count;
  ++event_count_;
  if (first_utime_ < 0) first_utime_ = utime;
  last_utime_ = utime;
  if (last_flush_utime_ < 0) last_flush_utime_ = utime;
  ++events_since_flush_;
  if (events_since_flush_ >= options_.flush_max_events ||
      utime - last_flush_utime_ >= options_.flush_interval_us) {
    // Handing data to the kernel is what survives a crash or kill -9, so it
    // follows session time; fsync (power loss) costs milliseconds per file, so
    // it is rate-limited in wall time, or a faster-than-real-time run would
    // spend all its time waiting for the disk.
    write_out(monotonic_ns() - last_sync_ns_ >= options_.sync_interval_ns, options_.csv_write_bytes == 0);
  }
}

int64_t SessionWriter::monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void SessionWriter::flush() {
  write_out(false, true);
  if (options_.fsync_on_flush) sync_now();
}

void SessionWriter::sync_now() {
  FILE* f = log_->f;
  if (::fsync(fileno(f)) != 0) fail(sys_error("cannot sync", log_path_, errno));
  for (auto& c : channels_) {
    if (c->fd >= 0 && ::fsync(c->fd) != 0) fail(sys_error("cannot sync", c->path, errno));
  }
  last_sync_ns_ = monotonic_ns();
}

// Hands everything written so far to the kernel (what survives kill -9) and,
// if `sync`, asks the sync thread to push it to the device (power loss).
// Unless `all_csv`, a CSV file's rows wait until csv_write_bytes.
void SessionWriter::write_out(bool sync, bool all_csv) {
  check_usable();
  if (syncer_) {
    const std::string e = syncer_->error();
    if (!e.empty()) fail(e);
  }
  sync = sync && syncer_ != nullptr;
  FILE* f = log_->f;
  if (std::fflush(f) != 0) fail(sys_error("cannot write", log_path_, errno));
  for (auto& c : channels_) {
    if (!c->pending.empty() && (all_csv || c->pending.size() >= options_.csv_write_bytes)) {
      if (!write_all(c->fd, c->pending.data(), c->pending.size())) {
        fail(sys_error("cannot write", c->path, errno));
      }
      c->pending.clear();
    }
  }
  if (sync) {
    syncer_->request();
    last_sync_ns_ = monotonic_ns();
  }
  last_flush_utime_ = last_utime_;
  events_since_flush_ = 0;
}

void SessionWriter::set_manifest(const std::string& key, nlohmann::json value) {
  if (reserved_key(key)) throw Error("manifest key '" + key + "' is written by the session writer");
  extra_[key] = std::move(value);
}

void SessionWriter::finish(const std::string& outcome, std::time_t end_utc) {
  check_usable();
  try {
    flush();
  } catch (const Error&) {
    close_files();
    release_space();
    finished_ = true;
    outcome_ = "error: " + error_;
    try {
      write_manifest();
    } catch (const Error&) {
      // The first error (below) is the one worth reporting.
    }
    throw;
  }
  close_files();
  release_space();
  finished_ = true;
  outcome_ = outcome;
  end_utc_ = end_utc;
  has_end_ = true;
  write_manifest();
}

void SessionWriter::close_files() noexcept {
  syncer_.reset();  // joined before any descriptor it syncs is closed
  log_.reset();  // lcm_eventlog_destroy closes (and flushes) the FILE, before its buffer goes
  for (auto& c : channels_) {
    if (c->fd >= 0) ::close(c->fd);
    c->fd = -1;
  }
}

void SessionWriter::write_manifest() {
  nlohmann::json m = extra_;
  m["format"] = "bws-session/1";
  m["session_id"] = id_;
  m["kind"] = options_.kind;
  m["seed"] = options_.seed;
  m["software"] = {{"name", "bws"}, {"version", options_.software_version}};
  m["parameters"] = options_.parameters;
  m["start_utc"] = utc_iso8601(options_.start_utc);
  m["end_utc"] = has_end_ ? nlohmann::json(utc_iso8601(end_utc_)) : nlohmann::json();
  m["outcome"] = outcome_;
  m["events"] = event_count_;
  m["first_utime"] = first_utime_;
  m["last_utime"] = last_utime_;
  nlohmann::json files = {{"log", kLogName}};
  if (!options_.write_csv) files["csv"] = nullptr;  // not written: `bws export SESSION --csv` makes it
  nlohmann::json chans = nlohmann::json::object();
  for (const auto& c : channels_) {
    chans[c->name] = {{"type", c->type_name}, {"events", c->count}};
    if (options_.write_csv) chans[c->name]["csv"] = "csv/" + c->name + ".csv";
  }
  m["files"] = files;
  m["channels"] = chans;
  write_file_atomic(dir_ + "/" + kManifestName, m.dump(2) + "\n");
}

}  // namespace capture
}  // namespace bws
