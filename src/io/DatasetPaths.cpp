#include "winnav/io/DatasetPaths.h"

#include "winnav/core/Error.h"

namespace winnav::io {

DatasetPaths DatasetPaths::open(const std::filesystem::path& root) {
  std::error_code ec;
  WINNAV_CHECK(std::filesystem::is_directory(root, ec), root.string(),
               ": dataset root is not a directory");
  DatasetPaths paths(root);
  WINNAV_CHECK(std::filesystem::is_regular_file(paths.scanList(), ec), paths.scanList().string(),
               ": missing (a dataset root holds connectivity/scans.txt)");
  return paths;
}

std::filesystem::path DatasetPaths::episodes(Task task, const std::string& split) const {
  const std::filesystem::path file = task == Task::kR2R
                                         ? root_ / "R2R" / ("R2R_" + split + ".json")
                                         : root_ / "REVERIE" / ("REVERIE_" + split + ".json");
  std::error_code ec;
  WINNAV_CHECK(std::filesystem::is_regular_file(file, ec), file.string(), ": no such split '",
               split, "' for task ", taskName(task));
  return file;
}

}  // namespace winnav::io
