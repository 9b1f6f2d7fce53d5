#pragma once

// Helpers of the PCD and PLY header vetting (pcd_reader.cc, ply_reader.cc),
// defined in header_text.cc; not installed.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sqgrasp::internal {

/// Longest header either reader vets, in bytes (1 MiB).
inline constexpr std::uint64_t kMaxHeaderBytes = std::uint64_t{1} << 20;

/// Header counts are capped here before multiplying them (2^31 each), so
/// that products of two stay in range.
inline constexpr std::uint64_t kMaxHeaderCount = std::uint64_t{1} << 31;

/// A count in a header: a non-negative integer of at most 19 digits.
/// @throws std::invalid_argument (FailRead()) naming `key` and `word`
/// otherwise.
std::uint64_t ParseHeaderCount(const std::string& path, const std::string& key,
                               const std::string& word);

/// The words of a header line, split at white space.
std::vector<std::string> SplitWords(const std::string& line);

/// The size of the file at `path` in bytes, or 0 when it cannot be read.
std::uint64_t FileSizeOrZero(const std::string& path);

/// Bytes of a file of `file_size` bytes after its first `offset` ones (0
/// when there are none).
constexpr std::uint64_t BytesAfter(std::uint64_t file_size, std::uint64_t offset) {
  return file_size > offset ? file_size - offset : 0;
}

}  // namespace sqgrasp::internal
