#pragma once
// Atomic replacement of a small file (the session manifest): a reader sees
// either the old or the new content, never a partial one, even after a crash
// or power loss. Sequence: write PATH.tmp, fsync it, rename over PATH, fsync
// the directory so the rename itself is durable.

#include <string>

namespace bws {
namespace capture {

// Throws bws::Error naming the path and the system reason on any failure; on
// failure PATH keeps its previous content (the .tmp file is removed).
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace capture
}  // namespace bws
