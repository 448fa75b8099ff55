#include "session/console/unix_address.hpp"

#include "core/error.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <system_error>
#include <unistd.h>

namespace bws::console {

UnixAddress::UnixAddress(const std::string& path) {
  addr_.sun_family = AF_UNIX;
  if (path.size() < sizeof addr_.sun_path) {
    std::memcpy(addr_.sun_path, path.c_str(), path.size() + 1);
    return;
  }
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  dir_fd_ = open(dir.c_str(), O_PATH | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd_ < 0) throw std::system_error(errno, std::generic_category(), "cannot open the socket directory " + dir);
  const std::string via = "/proc/self/fd/" + std::to_string(dir_fd_) + "/" + name;
  if (via.size() >= sizeof addr_.sun_path) {
    close(dir_fd_);
    dir_fd_ = -1;
    throw Error("console: socket file name '" + name + "' is " + std::to_string(name.size()) +
                " bytes; a Unix socket's file name must be well under " + std::to_string(sizeof addr_.sun_path) +
                " (give a shorter --console PATH)");
  }
  std::memcpy(addr_.sun_path, via.c_str(), via.size() + 1);
}

UnixAddress::~UnixAddress() {
  if (dir_fd_ >= 0) close(dir_fd_);
}

}  // namespace bws::console
