#pragma once

// Not installed: shared by the perception writers, the CLI and the benchmarks.

#include <string>

namespace sqgrasp::internal {

/// Writes `bytes` to `path` through a temporary file in the same directory
/// (created with the process's usual file mode), flushed and then renamed
/// over `path`: `path` is either untouched or complete, and no temporary file
/// is left behind. Messages start with `caller` and name the path.
/// @throws std::invalid_argument when `path` names no file, its directory is
/// missing, no file can be created there, or `path` cannot be replaced (a
/// directory, say); std::runtime_error when writing or flushing fails.
void WriteFileAtomically(const std::string& caller, const std::string& path,
                         const std::string& bytes);

}  // namespace sqgrasp::internal
