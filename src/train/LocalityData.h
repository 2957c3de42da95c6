#pragma once
// Internal to winnav_train: the Locality Predictor's data — the features, depths and
// ground-truth maps of every viewpoint gathered into rows, the R2R paths of a split, the
// trajectories walked along them (teacher and perturbed, from several start headings) and the
// tensors of one step of a batch of trajectories.
#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "MapClasses.h"
#include "winnav/core/Rng.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/knowledge/LocalityMapTable.h"
#include "winnav/train/LocalityTrainer.h"

namespace winnav::train::detail {

// One step of a trajectory: the viewpoint (row of the gathered features), the agent's heading
// index and the previous move relative to the previous heading.
struct StepRef {
  int32_t row = 0;
  int8_t heading = 0;
  float relCos = 0, relSin = 0, start = 1;
};
using Trajectory = std::vector<StepRef>;

// Features, depths and ground-truth maps of every viewpoint of the split's scans, gathered
// into contiguous rows (row = viewpoint) so that batches are plain copies.
struct Gathered {
  int64_t dim = 0, cells = 0;
  std::vector<std::string> keys;
  std::vector<float> features;  // [rows, 12, dim]
  std::vector<float> depth;     // [rows, 12]
  std::vector<int8_t> maps;     // [rows, 12 headings, cells]
};

struct PathSplit {
  std::vector<std::vector<int32_t>> paths;  // rows along each unique R2R path
  std::vector<int32_t> startHeading;        // R2R start heading index of each path
  std::vector<int32_t> scanOfPath;          // GraphSet index
  std::vector<std::vector<std::string>> ids;  // ids of the episodes on each path (EpisodeRecord::id)
};

struct LocalityWorld {
  io::DatasetPaths paths;
  graph::GraphSet graphs;
  std::unique_ptr<features::InMemoryStore> store;
  knowledge::LocalityMapTable table;
  Gathered data;
  // Rows of each graph node: rowOfNode[scan][node].
  std::vector<std::vector<int32_t>> rowOfNode;
};


/// The ground-truth map geometry and label rule of a predictor run's config.
knowledge::LocalityMapConfig mapConfigOf(const LocalityTrainConfig& config);

/// Loads the graphs, the feature store and the ground-truth maps of `root` by `maps` and
/// gathers every viewpoint that has both; throws Error naming the features file when it holds
/// none or has no depth summaries.
LocalityWorld loadLocalityWorld(const std::filesystem::path& root, const std::filesystem::path& featuresFile,
                                const knowledge::LocalityMapConfig& maps, const LocalityProgressFn& progress);
/// The unique R2R paths of `split` (cut where a viewpoint lacks features), the first
/// maxPaths of them when > 0; throws Error when none is usable.
PathSplit loadPathSplit(const LocalityWorld& w, const std::string& split, int32_t maxPaths);
/// Steps along `nodes` (graph nodes of one scan) from start heading index h0.
Trajectory walk(const LocalityWorld& w, int32_t scan, const std::vector<int32_t>& nodes, int32_t h0);
/// A perturbed copy of a path: at each step, with probability p, a random neighbour instead of
/// the path's next node, then the shortest way on to the goal (at most path length + 4 steps).
std::vector<int32_t> perturb(const graph::NavGraph& g, const std::vector<int32_t>& path, double p, Rng& rng);
/// `headings` trajectories per path (the first from R2R's start heading, the others random),
/// each with a perturbed twin when `train` and perturbP > 0; empty ones dropped. `pathOf`, when
/// given, receives each trajectory's path index.
std::vector<Trajectory> makeTrajectories(const LocalityWorld& w, const PathSplit& split, int32_t headings,
                                         double perturbP, uint64_t seed, bool train,
                                         std::vector<int32_t>* pathOf = nullptr);

/// Tensors of step t of a batch of trajectories (rows past a trajectory's end are padding).
struct StepBatch {
  torch::Tensor features, depth, heading, action, target, rowMask, centreType;
};
StepBatch stepBatch(const Gathered& d, const std::vector<const Trajectory*>& batch, size_t t);

/// Batches of `size` trajectories, in a seeded order when `shuffle`.
std::vector<std::vector<const Trajectory*>> trajectoryBatches(const std::vector<Trajectory>& all, int32_t size,
                                                              uint64_t seed, bool shuffle);
/// The longest trajectory's length.
size_t longest(const std::vector<const Trajectory*>& batch);

}  // namespace winnav::train::detail
