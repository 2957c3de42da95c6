#pragma once
/// View features of panoramas: for a key "<scan>_<viewpoint>", 36 view feature vectors (the
/// standard view order: index = 12·elevationLevel + headingStep) and a per-view depth summary
/// (metres to the nearest obstacle or neighbour in that direction; 0 when unknown).
///
/// Back ends: InMemoryStore (what builders fill), HDF5 (the HAMT/DUET layout: one dataset per
/// key at the root, shape [36, D], float32 or float64, and nothing else, so that Python's
/// `{k: f[k][...] for k in f}` reads a file; a key's depth summary, when present, is the
/// attribute kDepthAttribute of its dataset, float [36]; files of earlier winnav versions,
/// with the summaries in a group "/depth", are still read), the R2R ResNet TSV.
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

/// The attribute of a key's HDF5 dataset that holds its depth summary: float [36], metres.
inline constexpr char kDepthAttribute[] = "depth_m";

/// Loads an HDF5 store completely into memory (float64 datasets are converted). Throws Error
/// naming the file and the key for: not HDF5 or truncated, a dataset that is not 2-D [36, D],
/// D differing between keys, a non-float type, NaN/Inf values, a depth summary not of [36].
std::unique_ptr<InMemoryStore> loadHdf5(const std::filesystem::path& file);
/// Writes `store` in the HDF5 layout (float32), atomically (temporary file + rename).
void writeHdf5(const FeatureStore& store, const std::filesystem::path& file);
/// Loads an R2R ResNet TSV (columns scanId, viewpointId, image_w, image_h, vfov, features as
/// base64 float32 of 36·D values; D from the first row). Throws Error naming the file, the
/// line and the column.
std::unique_ptr<InMemoryStore> loadTsv(const std::filesystem::path& file);
/// Writes the TSV layout (for tests and conversions; image 640×480, vfov 60). The layout has no
/// depth summaries: they are not written (keysWithDepth tells whether a store would lose any).
void writeTsv(const FeatureStore& store, const std::filesystem::path& file);
/// Number of keys of `store` with a depth summary (what a TSV file would lose).
size_t keysWithDepth(const FeatureStore& store);
/// Throws Error naming `file` when `keysWithDepth` (of the keys a command uses) is 0. Only
/// the Locality Predictor needs depth summaries (locality train/eval/show, WIN agents on the
/// predicted map): its egocentric mapper places each view's feature in the cells its 30°
/// sector covers up to the view's depth. Every other command takes any [36, D] file.
void requireDepth(size_t keysWithDepth, const std::string& file);
/// Throws Error naming the file unless its extension is .hdf5, .h5 or .tsv.
void checkStoreExtension(const std::filesystem::path& file);
/// By extension: .hdf5/.h5 or .tsv.
std::unique_ptr<InMemoryStore> loadStore(const std::filesystem::path& file);
void writeStore(const FeatureStore& store, const std::filesystem::path& file);

}  // namespace winnav::features
