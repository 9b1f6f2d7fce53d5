#pragma once

#include <cstddef>
#include <cstdint>

namespace sqgrasp::internal {

/// FNV-1a, 64 bits: the checksum of reachability map files (reach_map.cc),
/// also used by the map fuzzer to make inputs whose checksum is right.
inline std::uint64_t Fnv1a(const char* data, std::size_t size) {
  std::uint64_t hash = 1469598103934665603ull;
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= static_cast<unsigned char>(data[i]);
    hash *= 1099511628211ull;
  }
  return hash;
}

}  // namespace sqgrasp::internal
