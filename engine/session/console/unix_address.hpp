#pragma once
// UnixAddress: a Unix-domain socket address for a path of any length.
// sockaddr_un holds at most 107 bytes of path, and a session folder deep in a
// build or data tree is easily longer. A path that does not fit is reached
// through its directory instead: the directory is opened (O_PATH) and the
// address becomes /proc/self/fd/N/<name>, which Linux resolves to the same
// file. The socket therefore always lives where the user asked for it. The
// directory descriptor stays open while this object lives, so bind() or
// connect() must be called before it goes.
//
// Errors: std::system_error (with errno) when a long path's directory cannot
// be opened; bws::Error when even the file name alone is too long.

#include <string>
#include <sys/socket.h>
#include <sys/un.h>

namespace bws::console {

class UnixAddress {
 public:
  explicit UnixAddress(const std::string& path);
  ~UnixAddress();
  UnixAddress(const UnixAddress&) = delete;
  UnixAddress& operator=(const UnixAddress&) = delete;

  const sockaddr* get() const { return reinterpret_cast<const sockaddr*>(&addr_); }
  socklen_t size() const { return sizeof addr_; }

 private:
  sockaddr_un addr_{};
  int dir_fd_ = -1;
};

}  // namespace bws::console
