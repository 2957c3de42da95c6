#pragma once
/// The dataset root layout shared by both worlds (SPEC section 3).
#include <filesystem>
#include <string>
#include <vector>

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

  /// Throws Error "<flag> <out>: ... is an input ...; give another path" when `out` is one of
  /// `inputs` or lies in one of the root's input folders (connectivity, R2R, REVERIE and its
  /// BBox, regions, metadata, houses). Files are compared by what they are (same inode through
  /// any link or spelling), so a command never overwrites what it reads.
  void refuseInputAsOutput(const std::filesystem::path& out, const std::string& flag,
                           const std::vector<std::filesystem::path>& inputs = {}) const;

 private:
  explicit DatasetPaths(std::filesystem::path root) : root_(std::move(root)) {}
  std::filesystem::path root_;
};

}  // namespace winnav::io
