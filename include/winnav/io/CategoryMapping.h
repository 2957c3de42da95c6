#pragma once
/// Loader for `metadata/category_mapping.tsv`: raw Matterport3D object names (as REVERIE's
/// BBox files spell them, "kitchen#cabinet") → mpcat40 categories (core/RoomTypes.h).
#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_map>

namespace winnav::io {

class CategoryMapping {
 public:
  /// Reads the tab-separated file (columns raw_category, mpcat40index, mpcat40 found by the
  /// header). Throws Error naming the file, line and column of a short line, an unknown mpcat40
  /// name or an index that disagrees with the name.
  static CategoryMapping load(const std::filesystem::path& file);

  /// The mpcat40 index of a raw name ('#' read as a space first, then the name as written), or
  /// −1 when the file lists neither.
  int32_t find(const std::string& rawName) const;

 private:
  std::unordered_map<std::string, int32_t> index_;
};

}  // namespace winnav::io
