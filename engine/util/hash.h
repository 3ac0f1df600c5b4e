#pragma once
// Portable hashing for seeds: the same input gives the same value on every platform and library
// (std::hash does not promise that).

#include <cstdint>
#include <cstring>
#include <string_view>

namespace saccade {

/// 64-bit FNV-1a of a byte string.
inline uint64_t Fnv1a(std::string_view bytes, uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

/// Mixes a double's bit pattern into a running FNV-1a hash.
inline uint64_t Fnv1a(double value, uint64_t h) {
  char bytes[sizeof(double)];
  std::memcpy(bytes, &value, sizeof(double));
  return Fnv1a(std::string_view(bytes, sizeof(double)), h);
}

/// Uniform double in [0, 1) from a 64-bit random word (53 bits of it).
inline double UnitFromBits(uint64_t word) { return static_cast<double>(word >> 11) * 0x1.0p-53; }

}  // namespace saccade
