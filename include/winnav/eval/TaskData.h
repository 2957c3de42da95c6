#pragma once
/// Everything needed to run or score one split of one task: the graphs of the split's scans,
/// the resolved episodes, the candidate tables and (REVERIE) the object index.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "winnav/graph/GraphSet.h"
#include "winnav/sim/CandidateTable.h"
#include "winnav/sim/EpisodeSet.h"
#include "winnav/sim/ObjectIndex.h"

namespace winnav::eval {

struct TaskData {
  io::Task task = io::Task::kR2R;
  std::string split;
  std::filesystem::path episodesFile;
  graph::GraphSet graphs;
  sim::EpisodeSet episodes;
  std::unique_ptr<sim::CandidateTable> tables;  ///< null when loaded for scoring only
  std::optional<sim::ObjectIndex> objects;  ///< REVERIE only

  /// What a caller needs: agents step an environment (candidate tables of every view of every
  /// node); scoring a submission needs only the graphs, the episodes and the objects.
  enum class Use { kNavigate, kScore };

  /// Loads `split` of `task` from a dataset root, reading only the scans the split uses.
  /// Throws Error naming the file and field of any bad input.
  static TaskData load(const std::filesystem::path& root, io::Task task, const std::string& split,
                       Use use = Use::kNavigate);
};

}  // namespace winnav::eval
