#pragma once
/// @file
/// Replacing a file so that, whatever happens (a crash, a SIGKILL, a power cut, two writers at
/// once), its name holds either the old content or the whole new one.

#include <string>

namespace ppos::core {

/// Writes `bytes` to `path` durably and atomically: into a temporary file of its own in the
/// same directory (`path.tmp.<pid>.<n>`, so that concurrent writers never share one), flushed
/// to the device (fsync) and closed with its errors checked, renamed over `path`, and the
/// directory synced so that the rename itself survives a power cut. Of concurrent writers the
/// last rename wins, and each leaves a complete file. Throws std::runtime_error naming `path`
/// and the failed step (with errno's text); the temporary file is removed then and `path` is
/// untouched.
void write_file_durably(const std::string& path, const std::string& bytes);

}  // namespace ppos::core
