#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace sqgrasp::test {

/// The whole file as bytes (empty if it cannot be read): the CLI tests'
/// captured stdout, stderr and outputs.
inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace sqgrasp::test
