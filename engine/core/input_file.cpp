#include "core/input_file.hpp"

#include "core/error.hpp"

#include <sys/stat.h>

#include <algorithm>

namespace bws {

void require_regular_file(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;  // missing or unreadable: the open reports it
  if (S_ISDIR(st.st_mode)) throw Error(what + ": is a folder, not a file");
  if (!S_ISREG(st.st_mode)) throw Error(what + ": not a regular file (a device or a pipe)");
}

namespace {
size_t filled(const std::vector<std::string>& cells) {
  return static_cast<size_t>(std::count_if(cells.begin(), cells.end(), [](const std::string& c) { return !c.empty(); }));
}
}  // namespace

bool is_cut_off_last_row(bool at_end_of_file, const std::vector<std::string>& cells, size_t header_cells,
                         const std::vector<std::string>* previous) {
  if (!at_end_of_file) return false;
  return cells.size() < header_cells || (previous != nullptr && filled(cells) < filled(*previous));
}

std::string cut_off_row_warning(const std::string& path, long line) {
  return where(path, line, "the file ends inside this row (no newline, fewer cells than the rows before: cut off?); "
                           "row left out");
}

}  // namespace bws
