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

void DatasetPaths::refuseInputAsOutput(const std::filesystem::path& out, const std::string& flag,
                                      const std::vector<std::filesystem::path>& inputs) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const fs::path& in : inputs) {
    WINNAV_CHECK(!(fs::exists(out, ec) && fs::equivalent(out, in, ec)), flag, " ", out.string(), ": is ", in.string(),
                 ", an input of this command; give another path");
  }
  const fs::path folder = out.has_parent_path() ? out.parent_path() : fs::path(".");
  for (const char* sub : {"connectivity", "R2R", "REVERIE", "REVERIE/BBox", "regions", "metadata", "houses"}) {
    const fs::path inputFolder = root_ / sub;
    WINNAV_CHECK(!(fs::exists(inputFolder, ec) && fs::exists(folder, ec) && fs::equivalent(folder, inputFolder, ec)), flag, " ",
                 out.string(), ": lies in ", inputFolder.string(), ", a folder of the dataset's inputs; give another path");
  }
}

}  // namespace winnav::io
