// The oracle's pseudo-random numbers: SplitMix64, so that its sampled checks (traces, box
// traces, visibility pairs) draw the same points on every run and every machine.
#pragma once

#include <cstdint>

namespace gbsp::verify_random {

inline uint64_t splitMix(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A double in [0, 1) from the top 53 bits.
inline double unit(uint64_t& state) { return double(splitMix(state) >> 11) * 0x1p-53; }

}  // namespace gbsp::verify_random
