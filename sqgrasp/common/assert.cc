#include "sqgrasp/common/assert.h"

#include <filesystem>

namespace sqgrasp::internal {

void ThrowInvariantFailure(const char* condition, const char* function, const char* file, int line,
                           const std::string& details) {
  // The file name only: build machines' paths say nothing to a reader.
  const std::string file_name = std::filesystem::path(file).filename().string();
  std::string message = std::string(function) + "(): invariant '" + condition + "' failed at " +
                        file_name + ":" + std::to_string(line);
  if (!details.empty()) message += ": " + details;
  message += " (a bug of sqgrasp; please report it with the input that caused it)";
  throw InternalError(message);
}

}  // namespace sqgrasp::internal
