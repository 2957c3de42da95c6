#pragma once
/// The mpcat40 category of a REVERIE BBox object, one rule for every consumer (the semantic
/// sensor's object part, the agents' object tokens): a procedural scan (houses/<scan>.json
/// present) reads the house object's own category; a Matterport3D scan maps the raw name
/// through metadata/category_mapping.tsv ('#' read as ' ').
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <unordered_map>

#include "winnav/io/CategoryMapping.h"

namespace winnav::features {

/// The categories of one scan's objects.
class ScanObjectCategories {
 public:
  /// mpcat40 index of object `objId` named `rawName`. Throws Error naming `file` (where the
  /// object was read), the object and the field when it cannot be mapped.
  int32_t of(int64_t objId, const std::string& rawName, const std::string& file) const;

 private:
  friend class ObjectCategories;
  std::string scan_;
  std::filesystem::path houseFile_, mappingFile_;
  bool procedural_ = false;
  std::unordered_map<int64_t, int32_t> byObject_;  // procedural objId → mpcat40
  const io::CategoryMapping* mapping_ = nullptr;
};

/// The rule for a whole dataset root; the mapping file is read once, when present.
class ObjectCategories {
 public:
  explicit ObjectCategories(const std::filesystem::path& root);
  /// Reads the house file of a procedural scan (Error naming it for an object whose category
  /// is not an mpcat40 name). The result refers to this object: keep it alive.
  ScanObjectCategories scan(const std::string& scan) const;
  /// Whether houses/<scan>.json exists.
  bool procedural(const std::string& scan) const;

 private:
  std::filesystem::path root_, mappingFile_;
  std::optional<io::CategoryMapping> mapping_;
};

}  // namespace winnav::features
