#pragma once
/// View features of panoramas: for a key "<scan>_<viewpoint>", 36 view feature vectors (the
/// standard view order: index = 12·elevationLevel + headingStep) and a per-view depth summary
/// (metres to the nearest obstacle or neighbour in that direction; 0 when unknown).
///
/// Back ends: InMemoryStore (what builders fill), Hdf5Store (the HAMT/DUET layout: one dataset
/// per key, shape [36, D], float32 or float64; depth summaries, when present, in the group
/// "/depth" under the same keys, shape [36]), TsvStore (the R2R ResNet TSV, read-only).
/// Lookups are O(1); a loaded store is immutable and safe to share across threads (HDF5 reads
/// and writes are serialised internally: Debian's HDF5 is not thread-safe).
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "winnav/core/FastHash.h"
#include "winnav/core/ViewGrid.h"

namespace winnav::features {

/// "<scan>_<viewpoint>", the key every store uses.
inline std::string featureKey(const std::string& scan, const std::string& viewpoint) {
  return scan + "_" + viewpoint;
}

class FeatureStore {
 public:
  virtual ~FeatureStore() = default;
  /// Feature size D of every key.
  virtual int32_t dim() const = 0;
  virtual size_t size() const = 0;
  virtual bool contains(const std::string& key) const = 0;
  /// [36, D] row-major float32 of `key`. Throws Error naming the key (and the file) when the
  /// key is missing. The pointer stays valid for the store's lifetime.
  virtual const float* features(const std::string& key) const = 0;
  /// [36] depth summary of `key`, or nullptr when the store has none for it.
  virtual const float* depthM(const std::string& key) const = 0;
  /// All keys, sorted.
  virtual std::vector<std::string> keys() const = 0;
  /// Where the store came from (file path, or "memory"), for messages.
  virtual std::string source() const = 0;
};

/// A store held in memory: builders fill it, writers save it.
class InMemoryStore final : public FeatureStore {
 public:
  InMemoryStore(int32_t dim, std::string source = "memory");
  /// Adds or replaces `key`. `values` is [36, dim]; `depthM` empty or [36]. Throws Error on a
  /// wrong length or a NaN/Inf value, naming the key.
  void put(const std::string& key, const std::vector<float>& values,
           const std::vector<float>& depthM = {});

  int32_t dim() const override { return dim_; }
  size_t size() const override { return index_.size(); }
  bool contains(const std::string& key) const override { return index_.count(key) > 0; }
  const float* features(const std::string& key) const override;
  const float* depthM(const std::string& key) const override;
  std::vector<std::string> keys() const override;
  std::string source() const override { return source_; }

 private:
  struct Entry {
    size_t offset;
    bool hasDepth;
  };
  int32_t dim_;
  std::string source_;
  std::vector<float> values_;  // chunks of 36·dim
  std::vector<float> depth_;   // chunks of 36, aligned with values_
  std::unordered_map<std::string, Entry, FastStringHash> index_;
};

/// Loads an HDF5 store completely into memory (float64 datasets are converted). Throws Error
/// naming the file and the key for: not HDF5 or truncated, a dataset that is not 2-D [36, D],
/// D differing between keys, a non-float type, NaN/Inf values, a depth dataset not of [36].
std::unique_ptr<InMemoryStore> loadHdf5(const std::filesystem::path& file);
/// Writes `store` in the HDF5 layout (float32), atomically (temporary file + rename).
void writeHdf5(const FeatureStore& store, const std::filesystem::path& file);
/// Loads an R2R ResNet TSV (columns scanId, viewpointId, image_w, image_h, vfov, features as
/// base64 float32 of 36·D values; D from the first row). Throws Error naming the file, the
/// line and the column.
std::unique_ptr<InMemoryStore> loadTsv(const std::filesystem::path& file);
/// Writes the TSV layout (for tests and conversions; image 640×480, vfov 60). The layout has no
/// depth summaries: they are not written (tsvDropsDepth tells whether a store would lose any).
void writeTsv(const FeatureStore& store, const std::filesystem::path& file);
/// Number of keys of `store` whose depth summary a TSV file cannot hold.
size_t tsvDropsDepth(const FeatureStore& store);
/// Throws Error naming the file unless its extension is .hdf5, .h5 or .tsv.
void checkStoreExtension(const std::filesystem::path& file);
/// By extension: .hdf5/.h5 or .tsv.
std::unique_ptr<InMemoryStore> loadStore(const std::filesystem::path& file);
void writeStore(const FeatureStore& store, const std::filesystem::path& file);

}  // namespace winnav::features
