#pragma once
// Internal to winnav_train: a `winnav locality train` run folder as the other code reads it —
// its config.json, its best model, and the frozen predictor the WIN agents step.
#include <cstdint>
#include <filesystem>

#include "winnav/models/LocalityPredictor.h"
#include "winnav/train/LocalityTrainConfig.h"

namespace winnav::train::detail {

/// config.json of a predictor run: the config, the feature file it trained on and its D.
struct LocalityRunConfig {
  LocalityTrainConfig config;
  std::filesystem::path features;
  int64_t dim = 0;
};
/// Throws Error naming config.json and the field.
LocalityRunConfig readLocalityRun(const std::filesystem::path& runDir);

/// best.pt of the run, in eval mode; throws Error naming best.pt when it is missing or unreadable.
models::LocalityPredictor loadBestPredictor(const std::filesystem::path& runDir, const LocalityRunConfig& run);

struct FrozenPredictor {
  models::LocalityPredictor net{nullptr};  ///< best.pt, in eval mode, no gradients
  knowledge::LocalityMapConfig maps;  ///< its grid, cell size and ground-truth rule (mapConfigOf)
  int64_t featureDim = 0;
  std::filesystem::path features;  ///< the feature file it was trained on
};

/// Loads best.pt and config.json of `runDir`; throws Error naming the file and field.
FrozenPredictor loadFrozenPredictor(const std::filesystem::path& runDir);

}  // namespace winnav::train::detail
