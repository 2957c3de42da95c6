#pragma once
/// The dataset root layout shared by both worlds (SPEC section 3).
#include <filesystem>
#include <string>

#include "winnav/io/Episodes.h"

namespace winnav::io {

/// Paths inside a dataset root. open() checks that the root looks like one.
class DatasetPaths {
 public:
  /// Throws Error when `root` is not a directory or lacks connectivity/scans.txt.
  static DatasetPaths open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path connectivityDir() const { return root_ / "connectivity"; }
  std::filesystem::path scanList() const { return connectivityDir() / "scans.txt"; }
  std::filesystem::path connectivity(const std::string& scan) const {
    return connectivityDir() / (scan + "_connectivity.json");
  }
  /// R2R/R2R_<split>.json or REVERIE/REVERIE_<split>.json. Throws Error naming the missing
  /// file when the split does not exist.
  std::filesystem::path episodes(Task task, const std::string& split) const;
  std::filesystem::path bboxDir() const { return root_ / "REVERIE" / "BBox"; }
  std::filesystem::path objectPositions() const { return root_ / "REVERIE" / "objpos.json"; }
  std::filesystem::path roomLabels() const { return root_ / "regions" / "vp2room_label.json"; }

 private:
  explicit DatasetPaths(std::filesystem::path root) : root_(std::move(root)) {}
  std::filesystem::path root_;
};

}  // namespace winnav::io
