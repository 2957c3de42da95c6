#pragma once
/// The benchmark behind `winnav bench world`: how fast the procedural world is generated and
/// rendered (the README's world rows).
#include <cstdint>

namespace winnav::bench {

struct WorldBenchResult {
  int32_t houses = 0;
  int64_t viewpoints = 0;      ///< over all generated houses
  double generateS = 0;        ///< generating the houses with viewpoints and connectivity, 1 thread
  double viewsPerS1 = 0;       ///< 160x120 RGB-D views rendered per second on 1 thread
  double viewsPerS2 = 0;       ///< the same on 2 threads
};

/// Generates `houses` houses of the default world config with `seed` (one thread), then renders
/// the panoramas of up to 8 viewpoints per house on 1 and on 2 threads after a short warm-up.
WorldBenchResult runWorldBench(int32_t houses, uint64_t seed);

}  // namespace winnav::bench
