#pragma once
/// Locality Map ground truth of every viewpoint of a dataset root for the 12 discretized
/// headings, stored compactly (one int8 per cell) and loaded in O(1) per lookup.
/// File layout (little endian): "WNLM" magic, uint32 version 2, int32 grid, float64 cellM,
/// float64 labelRadiusM, uint8 label rule (0 nearest, 1 extent; absent in version 1 files,
/// which are all nearest), uint32 numKeys; per key: uint16 length + bytes; then
/// int8 cells [numKeys, 12, grid, grid].
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "winnav/core/FastHash.h"
#include "winnav/core/ViewGrid.h"
#include "winnav/knowledge/LocalityMap.h"

namespace winnav::knowledge {

/// The 12 headings of core/ViewGrid.h, under the name the table's callers (train) use.
constexpr int32_t kNumHeadings = kHeadingCount;

class LocalityMapTable {
 public:
  /// Every included viewpoint of every scan: from houses/<scan>.json where it exists
  /// (procedural), else from regions/vp2room_label.json (labelled viewpoints; region −1 counts
  /// as no label) by config.labels; the extent rule reads REVERIE's BBox files and objpos.json
  /// where the root has them, else builds extents from the viewpoints alone. Parallel over
  /// scans, deterministic. `only` (when not empty) limits the table to those scans.
  static LocalityMapTable build(const std::filesystem::path& root, const LocalityMapConfig& config,
                                const std::function<void(int32_t, int32_t)>& progress = {},
                                const std::vector<std::string>& only = {});
  /// Reads a saved table; throws Error naming the file for a wrong magic, version, sizes or a
  /// truncated file.
  static LocalityMapTable load(const std::filesystem::path& file);
  void save(const std::filesystem::path& file) const;

  const LocalityMapConfig& config() const { return config_; }
  size_t size() const { return keys_.size(); }
  bool contains(const std::string& key) const { return index_.count(key) > 0; }
  /// Cells [grid·grid] of key "<scan>_<viewpoint>" at heading index 0..11 (heading = index·30°).
  /// Throws Error for an unknown key or heading index.
  const int8_t* map(const std::string& key, int32_t headingIndex) const;
  const std::vector<std::string>& keys() const { return keys_; }
  /// The share of cells that are not kCellUnknown, over every map, by ring: ring k holds the
  /// cells k cells from the centre (Chebyshev distance), k = 0 .. grid / 2.
  std::vector<double> knownByRing() const;

 private:
  void add(const std::string& key, const std::vector<int8_t>& cells12);
  LocalityMapConfig config_;
  std::vector<std::string> keys_;
  std::vector<int8_t> cells_;
  std::unordered_map<std::string, size_t, FastStringHash> index_;
};

}  // namespace winnav::knowledge
