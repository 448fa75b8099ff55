#include "core/input_file.hpp"

#include "core/error.hpp"

#include <sys/stat.h>

namespace bws {

void require_regular_file(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;  // missing or unreadable: the open reports it
  if (S_ISDIR(st.st_mode)) throw Error(what + ": is a folder, not a file");
  if (!S_ISREG(st.st_mode)) throw Error(what + ": not a regular file (a device or a pipe)");
}

}  // namespace bws
