#include "sqgrasp/perception/internal/header_text.h"

#include <cctype>
#include <filesystem>
#include <sstream>
#include <system_error>

#include "sqgrasp/perception/internal/cloud_reader.h"

namespace sqgrasp::internal {

std::uint64_t ParseHeaderCount(const std::string& path, const std::string& key,
                               const std::string& word) {
  std::uint64_t value = 0;
  bool valid = !word.empty() && word.size() <= 19;
  for (const char c : word) valid = valid && std::isdigit(static_cast<unsigned char>(c));
  if (valid) value = std::stoull(word);
  if (!valid) {
    FailRead(path, "could not be parsed (its header value " + key + " '" + word +
                       "' is not a count); check its header.");
  }
  return value;
}

std::vector<std::string> SplitWords(const std::string& line) {
  std::istringstream words(line);
  std::vector<std::string> tokens;
  for (std::string word; words >> word;) tokens.push_back(word);
  return tokens;
}

std::uint64_t FileSizeOrZero(const std::string& path) {
  std::error_code error;
  const std::uint64_t file_size = std::filesystem::file_size(path, error);
  return error ? 0 : file_size;
}

}  // namespace sqgrasp::internal
