#pragma once
/// Episodes of one split resolved against the navigation graphs: one Episode per instruction.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "winnav/graph/GraphSet.h"
#include "winnav/io/Episodes.h"

namespace winnav::io {
class DatasetPaths;
}

namespace winnav::sim {

/// One instruction to follow.
struct Episode {
  std::string instrId;              ///< "<id>_<k>", the submission key
  int32_t record = 0;               ///< index into EpisodeSet::records()
  int32_t instruction = 0;          ///< k
  int32_t scanIndex = 0;            ///< index into the GraphSet
  std::vector<graph::NodeId> path;  ///< reference path (only the start in test splits)
  graph::NodeId start = graph::kInvalidNode;
  /// Last node of the reference path; kInvalidNode when the split has no reference (test).
  graph::NodeId goal = graph::kInvalidNode;
  double headingRad = 0;
  std::optional<int64_t> objId;  ///< REVERIE goal object
  bool hasReference() const { return goal != graph::kInvalidNode; }
};

class EpisodeSet {
 public:
  /// Loads `<root>/R2R/R2R_<split>.json` (or REVERIE) and resolves it against `graphs`.
  static EpisodeSet load(const io::DatasetPaths& paths, io::Task task, const std::string& split,
                         const graph::GraphSet& graphs);
  /// Resolves records read from `file` (used in messages). Throws Error naming file, entry and
  /// field when a scan is unknown, a viewpoint is not an included viewpoint of its scan, or a
  /// path step is not a navigable edge. A path of one viewpoint is a test episode (no goal).
  static EpisodeSet resolve(std::vector<io::EpisodeRecord> records, io::Task task,
                            const std::string& file, const graph::GraphSet& graphs);

  io::Task task() const { return task_; }
  const std::vector<io::EpisodeRecord>& records() const { return records_; }
  const std::vector<Episode>& episodes() const { return episodes_; }
  size_t size() const { return episodes_.size(); }
  const Episode& operator[](size_t i) const { return episodes_[i]; }
  /// Index of an instruction id, or nullopt. `hint` is where the caller expects it (files
  /// usually list instructions in split order); a right hint skips the hash lookup.
  std::optional<size_t> find(const std::string& instrId, size_t hint = SIZE_MAX) const;
  /// Distinct scans used, in first-use order.
  std::vector<std::string> scans(const graph::GraphSet& graphs) const;

 private:
  io::Task task_ = io::Task::kR2R;
  std::vector<io::EpisodeRecord> records_;
  std::vector<Episode> episodes_;
  std::unordered_map<std::string, size_t> index_;
};

}  // namespace winnav::sim
