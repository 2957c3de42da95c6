#pragma once
/// The benchmark behind `winnav bench features`: feature store lookup latency (the README's
/// HDF5 store row).
#include <cstddef>
#include <filesystem>

namespace winnav::bench {

struct FeatureStoreBenchResult {
  size_t keys = 0;         ///< viewpoints in the store
  double lookupNs = 0;     ///< mean time of one features() lookup of a random key
  double checksum = 0;     ///< sum of the first value of every looked-up entry (keeps the loop)
};

/// Loads the store `file` and times 200k lookups of keys drawn with a fixed seed. Throws Error
/// for a bad file or a store without keys.
FeatureStoreBenchResult runFeatureStoreBench(const std::filesystem::path& file);

}  // namespace winnav::bench
