#pragma once
// Counter-based random streams: draw n of a stream with key k is SplitMix64's output mix(k + n gamma)
// (Steele, Lea & Flood 2014, the generator of java.util.SplittableRandom). Any draw can be computed
// independently, so no state is shared and results cannot depend on threads or call order.
#include <cstdint>

namespace psofnn::detail {

constexpr std::uint64_t kGamma = 0x9e3779b97f4a7c15ULL;

inline std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

//! The key of stream `index` of a seed.
inline std::uint64_t stream_key(std::uint64_t seed, std::uint64_t index) {
  return mix64(mix64(seed) + (index + 1) * kGamma);
}

// Two uniforms in [0, 1) from the halves of one draw: 32 bits are the resolution PSO needs.
inline double high_unit(std::uint64_t bits) { return static_cast<double>(static_cast<std::uint32_t>(bits >> 32)) * 0x1p-32; }
inline double low_unit(std::uint64_t bits) { return static_cast<double>(static_cast<std::uint32_t>(bits)) * 0x1p-32; }

}  // namespace psofnn::detail
