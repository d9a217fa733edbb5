// Reproducible randomness (SPEC section 2): every draw is a pure function of
// (dataset seed, scene index, view index, purpose), never of thread order.
//
//   Rng rng(DeriveSeed(seed, scene, view, Purpose::kCamera));
//
// The generator and its distributions are our own (std:: distributions are
// implementation-defined), so the same seed gives the same bytes with any
// standard library.
#pragma once

#include <cmath>
#include <cstdint>

namespace occ {

// Purposes separate the random streams of one (scene, view).
enum class Purpose : uint64_t {
  kLayout = 1,
  kCamera = 2,
  kLight = 3,
  kBackground = 4,
  kOccluders = 5,
  kModelVariant = 6,
  kDetectorNoise = 7,
  kViewSubset = 8,
  kMaterial = 9,
  kAimedOccluders = 10,
  kDetectorTraining = 20,  // ellipse-cnn: (seed, iteration, slot)
};

// SplitMix64 finaliser: a bijective 64-bit mix.
constexpr uint64_t Mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

constexpr uint64_t DeriveSeed(uint64_t seed, uint64_t scene, uint64_t view, Purpose purpose,
                              uint64_t extra = 0) {
  uint64_t h = Mix64(seed);
  h = Mix64(h ^ scene);
  h = Mix64(h ^ (view + 0x632be59bd9b4e019ULL));
  h = Mix64(h ^ static_cast<uint64_t>(purpose));
  return Mix64(h ^ extra);
}

// xoshiro256** seeded by SplitMix64.
class Rng {
 public:
  explicit Rng(uint64_t seed) {
    uint64_t x = seed;
    for (uint64_t& s : s_) {
      x += 0x9e3779b97f4a7c15ULL;
      uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      s = z ^ (z >> 31);
    }
  }

  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return (Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [lo, hi] (inclusive), unbiased (rejection).
  int64_t UniformInt(int64_t lo, int64_t hi) {
    const uint64_t span = static_cast<uint64_t>(hi - lo) + 1;
    if (span == 0) return static_cast<int64_t>(Next());
    const uint64_t limit = UINT64_MAX - UINT64_MAX % span;
    uint64_t x;
    do x = Next();
    while (x >= limit);
    return lo + static_cast<int64_t>(x % span);
  }
  // Standard normal (Box-Muller; one value per call, deterministic).
  double Normal() {
    double u1 = Uniform();
    while (u1 <= 0) u1 = Uniform();
    const double u2 = Uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  double Normal(double mean, double sd) { return mean + sd * Normal(); }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace occ
