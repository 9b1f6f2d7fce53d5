#include "sqgrasp/common/atomic_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace sqgrasp {
namespace {

std::string ErrnoText(int error) { return std::strerror(error); }

// Creation mode of new files under the process umask (mkstemp uses 0600).
mode_t NewFileMode() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

}  // namespace

namespace {

// Writes `bytes` to a new temporary file beside `path`, flushed and closed,
// and returns its name; `path` is not touched.
std::string WriteTemporary(const std::string& caller, const std::string& path,
                           const std::string& bytes) {
  namespace fs = std::filesystem;
  const auto bad_path = [&caller](const std::string& problem) {
    throw std::invalid_argument(caller + ": " + problem);
  };
  const fs::path target(path);
  const std::string name = target.filename().string();
  const fs::path directory = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code error;
  if (name.empty() || name == "." || name == "..") {
    bad_path("output '" + path + "' names no file; pass a file path such as out.json.");
  }
  if (!fs::is_directory(directory, error)) {
    bad_path("output directory '" + directory.string() + "' of '" + path +
             "' does not exist; create it first.");
  }
  // A rename would replace a device, pipe or socket (/dev/full, /dev/stdout)
  // by a regular file.
  const fs::file_status status = fs::status(target, error);
  // (A directory is left to the rename, which fails and says so.)
  if (fs::exists(status) && !fs::is_regular_file(status) && !fs::is_directory(status)) {
    bad_path("output '" + path +
             "' exists and is not a regular file; pass a file path (leave out -o for stdout).");
  }

  const std::string pattern = (directory / ("." + name + ".tmp-XXXXXX")).string();
  std::vector<char> temp_name(pattern.begin(), pattern.end());
  temp_name.push_back('\0');
  const int fd = ::mkstemp(temp_name.data());
  if (fd < 0) {
    bad_path("cannot create a file in '" + directory.string() + "' (" + ErrnoText(errno) +
             "); check that the directory is writable.");
  }
  const std::string temporary(temp_name.data());
  // Removes the temporary file and reports; the target is never touched.
  const auto abandon = [&](const std::string& step, int step_error) {
    ::close(fd);
    ::unlink(temporary.c_str());
    throw std::runtime_error(caller + ": writing '" + path + "' failed while " + step + " (" +
                             ErrnoText(step_error) + "); check the free space.");
  };
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) abandon("writing", errno);
    written += static_cast<std::size_t>(n);
  }
  if (::fchmod(fd, NewFileMode()) != 0) abandon("setting permissions", errno);
  if (::fsync(fd) != 0) abandon("flushing", errno);
  if (::close(fd) != 0) {
    const int close_error = errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error(caller + ": writing '" + path + "' failed while closing (" +
                             ErrnoText(close_error) + "); check the free space.");
  }
  return temporary;
}

void Commit(const std::string& caller, const std::string& temporary, const std::string& path) {
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int rename_error = errno;
    ::unlink(temporary.c_str());
    throw std::invalid_argument(caller + ": cannot replace '" + path + "' (" +
                                ErrnoText(rename_error) +
                                "); check that it is not a directory and that its directory is "
                                "writable.");
  }
}

}  // namespace

void WriteFileAtomically(const std::string& caller, const std::string& path,
                         const std::string& bytes) {
  Commit(caller, WriteTemporary(caller, path, bytes), path);
}

void WriteFilesAtomically(const std::string& caller,
                          const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::string> temporaries;
  try {
    for (const auto& [path, bytes] : files)
      temporaries.push_back(WriteTemporary(caller, path, bytes));
  } catch (...) {
    for (const std::string& temporary : temporaries) ::unlink(temporary.c_str());
    throw;
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    try {
      Commit(caller, temporaries[i], files[i].first);
    } catch (...) {
      for (std::size_t j = i + 1; j < files.size(); ++j) ::unlink(temporaries[j].c_str());
      throw;
    }
  }
}

}  // namespace sqgrasp
