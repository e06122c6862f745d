#pragma once
/// Atomic file output: readers of `target` see either its old content or the complete new one, never a
/// prefix. The bytes go to a fresh temporary file in the target's directory (same file system, so the
/// final rename(2) is atomic), which is fsync'ed and then renamed over the target.
///
///   write_file_atomically(path, [&](std::ostream& os) { os << ...; });
///
/// NB: a symlink at `target` is replaced by a regular file (rename does not follow links), and the new
/// file gets the default mode 0666 & ~umask, not the mode of the file it replaces.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace hexc::io {

/// Streams the output of `write` into a temporary file next to `target`, flushes it to disk and renames
/// it over `target`.
/// Pre: `write` only writes to the stream it is given.
/// Post on success: `target` holds exactly what `write` wrote. On any failure (the directory is missing
/// or read-only, a write or fsync fails, the disk is full, `write` throws) the temporary file is removed,
/// `target` is untouched, and std::runtime_error is thrown with a message naming `target` (a throwing
/// `write`'s message is included). Cost: one pass over the bytes, plus fsync.
void write_file_atomically(const std::filesystem::path& target, const std::function<void(std::ostream&)>& write);

/// Convenience form for content already in memory.
void write_file_atomically(const std::filesystem::path& target, std::string_view content);

}  // namespace hexc::io
