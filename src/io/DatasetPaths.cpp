#include "winnav/io/DatasetPaths.h"

#include <algorithm>
#include <string>
#include <vector>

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
  if (std::filesystem::is_regular_file(file, ec)) return file;
  // Name the splits that are there: <PREFIX>_<split>.json beside the one asked for.
  const std::string prefix = task == Task::kR2R ? "R2R_" : "REVERIE_";
  std::vector<std::string> splits;
  for (const auto& entry : std::filesystem::directory_iterator(file.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > prefix.size() + 5 && name.compare(0, prefix.size(), prefix) == 0 &&
        entry.path().extension() == ".json") {
      splits.push_back(name.substr(prefix.size(), name.size() - prefix.size() - 5));
    }
  }
  std::sort(splits.begin(), splits.end());
  std::string known;
  for (const std::string& s : splits) known += (known.empty() ? "" : ", ") + s;
  fail(file.string(), ": no such split '", split, "' for task ", taskName(task), " (",
       known.empty() ? "no splits in " + file.parent_path().string() : "valid: " + known, ")");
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
