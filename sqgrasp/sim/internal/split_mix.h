#pragma once

// Not installed: seed mixing shared by the simulator's sources.

#include <cstdint>

namespace sqgrasp::sim::internal {

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): independent-looking
/// seeds (rounds, views, image rows) from consecutive integers.
inline std::uint64_t MixSeed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace sqgrasp::sim::internal
