#include "winnav/eval/TaskData.h"

#include <algorithm>

#include "winnav/core/Error.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/ReverieObjects.h"

namespace winnav::eval {

TaskData TaskData::load(const std::filesystem::path& root, io::Task task, const std::string& split,
                        Use use) {
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  TaskData data;
  data.task = task;
  data.split = split;
  data.episodesFile = paths.episodes(task, split);
  auto records = io::loadEpisodes(task, data.episodesFile);
  // Only the scans the split needs; unknown ones are reported by resolve() against scans.txt.
  const auto known = io::loadScanList(paths.scanList());
  std::vector<std::string> scans;
  for (const auto& rec : records) {
    const bool listed = std::find(known.begin(), known.end(), rec.scan) != known.end();
    if (listed && std::find(scans.begin(), scans.end(), rec.scan) == scans.end()) {
      scans.push_back(rec.scan);
    }
  }
  WINNAV_CHECK(!records.empty(), data.episodesFile.string(), ": the split has no episodes");
  WINNAV_CHECK(!scans.empty(), data.episodesFile.string(), ": entry 0: field 'scan': unknown scan '",
               records.front().scan, "' (not in ", paths.scanList().string(), ")");
  data.graphs = graph::GraphSet::load(paths, scans);
  data.episodes =
      sim::EpisodeSet::resolve(std::move(records), task, data.episodesFile.string(), data.graphs);
  if (use == Use::kNavigate) data.tables = std::make_unique<sim::CandidateTable>(data.graphs);
  if (task == io::Task::kReverie) {
    data.objects.emplace(data.graphs, io::loadBBoxDir(paths.bboxDir(), scans));
  }
  return data;
}

}  // namespace winnav::eval
