#pragma once
/// Augmented instructions without a speaker model (`winnav augment`; what PREVALENT, ScaleVLN
/// and DUET's REVERIE data do with a trained speaker, done here with the world's instruction
/// generator, world/Instructions.h), in the train scans of a dataset root:
///  - R2R (`--task r2r`): shortest paths of 4–7 viewpoints and 5–20 m, described step by step;
///  - REVERIE (`--task reverie`): a goal object that some viewpoint sees, a start, and the
///    shortest path (5–7 viewpoints, 5–20 m, REVERIE's shape) to the nearest viewpoint that
///    sees it, with a remote-object instruction naming its room, floor and object.
/// What the root knows about each scan:
///  - procedural roots: the floor plan in houses/<scan>.json (rooms, doors, furniture);
///  - Matterport3D: a House built by describeMatterportScan() from the room labels, the
///    navigation graph and the REVERIE objects.
/// Train scans are the scans of the task's train file that no val_unseen or test file of
/// either task uses, so no evaluation house is ever described. The output is a file of the
/// task's format (R2R: `path_id`, `scan`, `path`, `heading`, `distance`, `instructions`;
/// REVERIE adds `id` = "<path_id>_<objId>" and `objId`) that `winnav train --aug` mixes into
/// training of that task.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "winnav/core/Fields.h"
#include "winnav/io/CategoryMapping.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/world/Instructions.h"

namespace winnav::world {

/// Path ids of augmented paths start here, far above any R2R or generated path id, so that
/// their instruction ids never collide with the train split's.
constexpr int64_t kAugmentPathIdBase = 100000000;

struct AugmentConfig {
  int32_t paths = 5000;        ///< paths over all train scans (each scan gets its share by size)
  int32_t instructions = 1;    ///< instructions per path
  uint64_t seed = 0;
  int32_t threads = 0;         ///< scans described in parallel (0: default); no effect on the output
  io::Task task = io::Task::kR2R;  ///< R2R paths or REVERIE items

  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("paths", "augmented paths over all train scans").flag("--paths").in(1, 500000), c.paths);
    visit(Field("instructions", "instructions per path").flag("--instructions").in(1, 5), c.instructions);
    visit(Field("seed", "random seed of the paths and their wording").flag("--seed"), c.seed);
    visit(Field("task", "r2r | reverie: R2R paths, or REVERIE items (a goal object and the path to it)").flag("--task"),
          c.task);
  }
  void validate() const { validateFields(*this, "augment"); }
};

/// What the instruction generator reads of one scan: a House and, per connectivity viewpoint
/// (file order), the PathStep it stands at (room −1 for excluded viewpoints).
struct DescribedScan {
  House house;
  std::vector<PathStep> steps;
};

/// A Matterport3D scan as a House: one Room per labelled region instance (its region code,
/// its floor, the bounding box of its viewpoints grown by 0.5 m); floors from the heights of
/// the rooms' viewpoints (a new floor where sorted room heights jump by more than 2 m); a Door
/// of 0.9 m at the midpoint of the first navigable edge between each pair of rooms on one
/// floor; one Object per REVERIE object of the scan (its objpos position, its BBox name, the
/// mpcat40 category of that name, the room of the nearest viewpoint that sees it, a 0.6 m
/// footprint, bottom 0.3 m below its centre). A viewpoint without a usable label takes the
/// room of the nearest labelled viewpoint. Throws Error naming the scan when no viewpoint of
/// it has a label.
DescribedScan describeMatterportScan(const io::ScanConnectivity& scan, const io::RoomLabels& labels,
                                     const std::vector<io::ViewpointObjects>& objects,
                                     const io::ObjectPositions& positions, const io::CategoryMapping* mapping);

struct AugmentReport {
  std::vector<std::string> scans;  ///< the train scans described
  int64_t paths = 0;
  int64_t instructions = 0;
  int64_t words = 0;
  /// (scan, first instruction) of the first few paths written, to show what the file holds.
  std::vector<std::pair<std::string, std::string>> examples;
};

/// Writes `out` (R2R JSON) for the train scans of `root`. `progress(done, total)` after each
/// scan. Deterministic in config.seed. Throws Error naming the file of any bad input, or when
/// the root has no train scans.
AugmentReport writeAugmented(const std::filesystem::path& root, const AugmentConfig& config,
                             const std::filesystem::path& out,
                             const std::function<void(int32_t, int32_t)>& progress = {});

}  // namespace winnav::world
