#pragma once
// Atomic replacement of a small file (the session manifest): a reader sees
// either the old or the new content, never a partial one, even after a crash
// or power loss. Sequence: write PATH.tmp, fsync it, rename over PATH, fsync
// the directory so the rename itself is durable.

#include <cstddef>
#include <string>

namespace bws {
namespace capture {

// Throws bws::Error naming the path and the system reason on any failure; on
// failure PATH keeps its previous content (the .tmp file is removed).
void write_file_atomic(const std::string& path, const std::string& content);

// Writes all of [data, data+n) to fd, retrying short writes and EINTR; false
// on any other error (errno says which).
bool write_all(int fd, const char* data, size_t n);

}  // namespace capture
}  // namespace bws
