#pragma once
// Every input a user names (subject, device config, model, dataset, gains,
// mounting, script, CSV, manifest, a file to hash) is read to its end. A
// device (/dev/zero), a pipe or a folder has no end, or no bytes, and a read
// of it hangs or fails with a misleading message; each reader calls this
// first.

#include <string>
#include <vector>

namespace bws {

// Throws bws::Error "<what>: not a regular file (a folder, a device or a
// pipe)" when `path` exists and is not a regular file (symbolic links are
// followed). A path that does not exist passes: the caller's open says so
// in its own words.
void require_regular_file(const std::string& path, const std::string& what);

// The rule every table reader applies to a file cut off inside its last row
// (an interrupted export or copy, a crash while writing): the last line, read
// without its newline (`at_end_of_file`), with fewer cells than the header or
// fewer filled cells than the row before it (cut just after a separator), is
// left out, and the reader warns with cut_off_row_warning(). A short row that
// ends with its newline is damage inside the file and stays an error.
// `previous` is null for the first row.
bool is_cut_off_last_row(bool at_end_of_file, const std::vector<std::string>& cells, size_t header_cells,
                         const std::vector<std::string>* previous);
// "path:line: the file ends inside this row (...); row left out"
std::string cut_off_row_warning(const std::string& path, long line);

}  // namespace bws
