#pragma once

#include <string>
#include <utility>
#include <vector>

namespace sqgrasp {

/// Writes `bytes` to `path` through a temporary file in the same directory
/// (created with the process's usual file mode), flushed and then renamed
/// over `path`: `path` is either untouched or complete, and no temporary file
/// is left behind. Messages start with `caller` and name the path. A target
/// that exists but is not a regular file (a device such as /dev/full, a
/// pipe) is refused rather than replaced.
/// @throws std::invalid_argument when `path` names no file, its directory is
/// missing, no file can be created there, or `path` cannot be replaced (a
/// directory, say); std::runtime_error when writing or flushing fails.
void WriteFileAtomically(const std::string& caller, const std::string& path,
                         const std::string& bytes);

/// Several files (path, bytes) as one: every temporary file is written
/// first, and only when all are complete are they renamed into place, so a
/// failure while writing leaves none of the targets changed. (Only a failing
/// rename after the first can leave the earlier ones replaced.) Targets that
/// exist but are not regular files (devices, pipes) are refused.
/// @throws as WriteFileAtomically.
void WriteFilesAtomically(const std::string& caller,
                          const std::vector<std::pair<std::string, std::string>>& files);

}  // namespace sqgrasp
