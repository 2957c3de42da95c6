#include "winnav/sim/EpisodeSet.h"

#include <algorithm>

#include "winnav/core/Error.h"
#include "winnav/io/DatasetPaths.h"

namespace winnav::sim {

EpisodeSet EpisodeSet::load(const io::DatasetPaths& paths, io::Task task, const std::string& split,
                            const graph::GraphSet& graphs) {
  const auto file = paths.episodes(task, split);
  return resolve(io::loadEpisodes(task, file), task, file.string(), graphs);
}

EpisodeSet EpisodeSet::resolve(std::vector<io::EpisodeRecord> records, io::Task task,
                               const std::string& file, const graph::GraphSet& graphs) {
  EpisodeSet set;
  set.task_ = task;
  set.records_ = std::move(records);
  for (size_t r = 0; r < set.records_.size(); ++r) {
    const io::EpisodeRecord& rec = set.records_[r];
    const auto scanIndex = graphs.find(rec.scan);
    WINNAV_CHECK(scanIndex.has_value(), file, ": entry ", r, ": field 'scan': unknown scan '",
                 rec.scan, "'");
    const graph::NavGraph& g = graphs.graph(*scanIndex);
    std::vector<graph::NodeId> path;
    for (size_t k = 0; k < rec.path.size(); ++k) {
      const auto node = g.find(rec.path[k]);
      WINNAV_CHECK(node.has_value(), file, ": entry ", r, ": field 'path'[", k, "]: viewpoint '",
                   rec.path[k], "' is not an included viewpoint of scan '", rec.scan, "'");
      if (!path.empty()) {
        WINNAV_CHECK(g.isEdge(path.back(), *node), file, ": entry ", r, ": field 'path'[", k,
                     "]: step '", rec.path[k - 1], "' -> '", rec.path[k],
                     "' is not a navigable edge of scan '", rec.scan, "'");
      }
      path.push_back(*node);
    }
    for (size_t k = 0; k < rec.instructions.size(); ++k) {
      Episode ep;
      ep.instrId = rec.instrId(k);
      ep.record = static_cast<int32_t>(r);
      ep.instruction = static_cast<int32_t>(k);
      ep.scanIndex = *scanIndex;
      ep.path = path;
      ep.start = path.front();
      ep.goal = path.size() > 1 ? path.back() : graph::kInvalidNode;
      ep.headingRad = rec.headingRad;
      ep.objId = rec.objId;
      const bool fresh = set.index_.emplace(ep.instrId, set.episodes_.size()).second;
      WINNAV_CHECK(fresh, file, ": entry ", r, ": instruction id '", ep.instrId, "' is used twice");
      set.episodes_.push_back(std::move(ep));
    }
  }
  return set;
}

std::optional<size_t> EpisodeSet::find(const std::string& instrId, size_t hint) const {
  if (hint < episodes_.size() && episodes_[hint].instrId == instrId) return hint;
  const auto it = index_.find(instrId);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> EpisodeSet::scans(const graph::GraphSet& graphs) const {
  std::vector<std::string> names;
  for (const auto& ep : episodes_) {
    const std::string& name = graphs.graph(ep.scanIndex).scan();
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

}  // namespace winnav::sim
