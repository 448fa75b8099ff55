#pragma once
// Every input a user names (subject, device config, model, dataset, gains,
// mounting, script, CSV, manifest, a file to hash) is read to its end. A
// device (/dev/zero), a pipe or a folder has no end, or no bytes, and a read
// of it hangs or fails with a misleading message; each reader calls this
// first.

#include <string>

namespace bws {

// Throws bws::Error "<what>: not a regular file (a folder, a device or a
// pipe)" when `path` exists and is not a regular file (symbolic links are
// followed). A path that does not exist passes: the caller's open says so
// in its own words.
void require_regular_file(const std::string& path, const std::string& what);

}  // namespace bws
