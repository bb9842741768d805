#pragma once
// Internal: counter-based random numbers. Every value is a pure function of (key, counter), so the
// noise is deterministic for (seed, frame, pixel) on every platform and independent of the order
// of evaluation (std::normal_distribution is implementation-defined: never used here).
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace sb::render::detail {

/// splitmix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mixer with full avalanche.
inline std::uint64_t Mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Key of one random stream (e.g. "frame field of frame 7 with seed 3").
inline std::uint64_t StreamKey(std::uint64_t seed, std::uint64_t frame, std::uint64_t stream) {
  return Mix64(Mix64(seed ^ 0x5851f42d4c957f2dULL) ^ Mix64(frame + 0x14057b7ef767814fULL) ^ (stream * 0x9e3779b97f4a7c15ULL));
}

inline std::uint64_t Hash(std::uint64_t key, std::uint64_t counter) { return Mix64(key + counter * 0x9e3779b97f4a7c15ULL); }

/// Uniform in [0, 1) from the top 24 bits.
inline float Uniform24(std::uint64_t h) { return static_cast<float>(h >> 40) * (1.0f / 16777216.0f); }

/// Approximately standard normal: Irwin–Hall sum of the four 16-bit chunks, centred and scaled
/// to unit variance (support ±3.46, kurtosis 2.7). Cheap (no log/sin) and, once blurred by the
/// 25-tap correlation kernel, indistinguishable from Gaussian. Used for the dense noise fields.
inline float IrwinHall4(std::uint64_t h) {
  const std::uint32_t s = static_cast<std::uint32_t>(h & 0xffff) + static_cast<std::uint32_t>((h >> 16) & 0xffff) +
                          static_cast<std::uint32_t>((h >> 32) & 0xffff) + static_cast<std::uint32_t>(h >> 48);
  // mean 4·65535/2, var 4·(65536² − 1)/12
  return (static_cast<float>(s) - 131070.0f) * (1.0f / 37837.23f);
}

/// Same from 32 bits (four bytes): two normals per 64-bit hash for the dense fields, where the
/// 25-tap blur (or, without it, the 1 mm quantisation) hides the 1021-level granularity.
inline float IrwinHall4x8(std::uint32_t h) {
  const std::uint32_t s = (h & 0xff) + ((h >> 8) & 0xff) + ((h >> 16) & 0xff) + (h >> 24);
  // mean 4·255/2, var 4·(256² − 1)/12
  return (static_cast<float>(s) - 510.0f) * (1.0f / 147.7973f);
}

/// Fills out[0, n) with approximately standard normal values of stream `key` (pairs per hash).
inline void NormalField(std::uint64_t key, float* out, std::size_t n) {
  std::size_t k = 0;
  for (; k + 1 < n; k += 2) {
    const std::uint64_t h = Hash(key, k >> 1);
    out[k] = IrwinHall4x8(static_cast<std::uint32_t>(h));
    out[k + 1] = IrwinHall4x8(static_cast<std::uint32_t>(h >> 32));
  }
  if (k < n) out[k] = IrwinHall4x8(static_cast<std::uint32_t>(Hash(key, k >> 1)));
}

/// Exact standard normal pair by Box–Muller from one 64-bit hash (for the few edge pixels).
inline void BoxMuller(std::uint64_t h, double* n1, double* n2) {
  const double u1 = (static_cast<double>(h >> 32) + 1.0) * (1.0 / 4294967297.0);  // (0, 1]
  const double u2 = static_cast<double>(h & 0xffffffffULL) * (1.0 / 4294967296.0);
  const double r = std::sqrt(-2.0 * std::log(u1));
  *n1 = r * std::cos(6.283185307179586 * u2);
  *n2 = r * std::sin(6.283185307179586 * u2);
}

}  // namespace sb::render::detail
