#pragma once
/// Loaders for R2R (`R2R/R2R_<split>.json`) and REVERIE v2 (`REVERIE/REVERIE_<split>.json`)
/// episode files. These check the file on its own (types, required fields, unique ids);
/// consistency with the navigation graphs (scan known, viewpoints exist, steps are edges) is
/// checked by sim::EpisodeSet, which has the graphs.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "winnav/core/EnumNames.h"

namespace winnav::io {

enum class Task { kR2R, kReverie };
inline const NameTable<Task, 2>& names(Task) {
  static constexpr NameTable<Task, 2> kNames{{{Task::kR2R, "r2r"}, {Task::kReverie, "reverie"}}};
  return kNames;
}

/// "r2r" / "reverie" ⇄ Task. Throws Error on an unknown name.
Task parseTask(const std::string& name);
const char* taskName(Task task);

/// One annotated path: an R2R path (3 instructions) or a REVERIE item.
struct EpisodeRecord {
  /// Base of the instruction ids: R2R "<path_id>", REVERIE "<path_id>_<objId>" (its `id`).
  std::string id;
  std::string scan;
  int64_t pathId = -1;            ///< -1 when the file has none (REVERIE test)
  std::vector<std::string> path;  ///< viewpoint ids; test splits hold only the start
  double headingRad = 0;          ///< start heading
  std::vector<std::string> instructions;
  std::optional<double> distanceM;  ///< R2R `distance` (absent in test)
  std::optional<int64_t> objId;     ///< REVERIE goal object (absent in test)

  /// Instruction id of instruction k: "<id>_<k>".
  std::string instrId(size_t k) const { return id + "_" + std::to_string(k); }
};

/// Loads an R2R file. Throws Error naming file, entry and field on any malformed content.
std::vector<EpisodeRecord> loadR2R(const std::filesystem::path& file);
/// Loads a REVERIE v2 file. Same guarantees; `id` must be "<path_id>_<objId>" when both exist.
std::vector<EpisodeRecord> loadReverie(const std::filesystem::path& file);
/// Dispatch on task.
std::vector<EpisodeRecord> loadEpisodes(Task task, const std::filesystem::path& file);

}  // namespace winnav::io
