#pragma once

#include <cstddef>
#include <cstdint>

namespace sqgrasp {

/// FNV-1a, 64 bits (Fowler, Noll & Vo): the checksum of reachability map
/// files, also used by the map fuzzer to make inputs whose checksum is right.
inline std::uint64_t Fnv1a(const char* data, std::size_t size) {
  std::uint64_t hash = 1469598103934665603ull;
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= static_cast<unsigned char>(data[i]);
    hash *= 1099511628211ull;
  }
  return hash;
}

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): independent-looking
/// seeds (rounds, views, image rows) from consecutive integers.
inline std::uint64_t MixSeed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace sqgrasp
