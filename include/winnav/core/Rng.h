#pragma once
/// Seeded random numbers. Every random component takes an explicit Rng; parallel work forks one
/// stream per item (Rng::forItem) so results do not depend on thread count or order.
#include <cstdint>
#include <random>

namespace winnav {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(mix(seed)) {}

  /// Independent stream for item `index` of a run seeded with `seed`.
  static Rng forItem(uint64_t seed, uint64_t index) { return Rng(mix(seed) ^ mix(index + 1)); }

  /// Uniform integer in [lo, hi] (inclusive).
  int64_t uniformInt(int64_t lo, int64_t hi) {
    return std::uniform_int_distribution<int64_t>(lo, hi)(engine_);
  }
  /// Uniform real in [0, 1).
  double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(engine_); }

  std::mt19937_64& engine() { return engine_; }

 private:
  // splitmix64 finaliser: decorrelates nearby seeds.
  static uint64_t mix(uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
  }
  std::mt19937_64 engine_;
};

}  // namespace winnav
