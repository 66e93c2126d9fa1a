// hsdpm/io/atomic_file.hpp - whole-file writes that never leave a half-written file behind.
//
// The content goes to PATH.tmp, is flushed to the disk (fsync), and PATH.tmp is renamed onto PATH;
// rename is atomic on POSIX file systems, so a reader (or a crash, or a second Ctrl-C) sees either
// the old file or the new one, never a torn one. Used for summary.json and case.resolved.json.
#pragma once

#include <filesystem>
#include <string>

namespace hsdpm::io {

// Replaces `path` with `content`. Throws RunError naming the file and the system's reason.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

}  // namespace hsdpm::io
