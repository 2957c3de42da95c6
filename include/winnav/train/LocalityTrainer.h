#pragma once
/// Training and evaluation of the Locality Predictor (paper III-D and eq. 7, SPEC section 9) on
/// either world: trajectories along the R2R train paths (teacher paths and perturbed ones that
/// step to a random neighbour and walk back to the goal, each from several start headings),
/// view features and depths from a feature store, targets from the Locality Map ground truth
/// (knowledge/LocalityMapTable) at the agent's heading rounded to the 12 discretized ones.
///
/// A run folder holds config.json (everything needed to rebuild the model), log.jsonl (one
/// line per epoch: train loss, val_unseen scores), the latest epoch's checkpoint set (model,
/// AdamW state; last.json with the epoch, the best score and the set's checksums, as the
/// agent trainer writes it; last.pt / last.optim.pt link to it) and best.pt (the
/// model of the best val_unseen mean IoU; early stopping after `patience` epochs without a
/// better one). Resuming continues after the last finished epoch with the same batches and
/// dropout draws as an uninterrupted run.
///
/// Evaluation scores the predictor against two references computed in the same pass:
///  - prior-only: per cell, the likeliest of "the current room's type", "none" and "the most
///    likely neighbour type of the current room" (the connected adjacency matrix of the train
///    scans), weighted by how often each happens at that cell on the train maps;
///  - visible-only: the projected map read by the per-cell probe where it is visible, the
///    current room's type elsewhere.
/// Both references take the current room's type from what the agent sees (the probe's
/// likeliest room type at the centre cell), as the predictor has to. A third row,
/// prior-only with the true room (the centre cell's label), shows how much of the prior's
/// score is the room-type perception.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "winnav/io/JsonReader.h"
#include "winnav/train/LocalityTrainConfig.h"

namespace winnav::models {
struct LocalityPredictorOptions;
}

namespace winnav::train {

/// Scores of one method on one split (cells with a known ground truth).
struct LocalityMetrics {
  double accuracy = 0;        ///< all cells
  double hiddenAccuracy = 0;  ///< cells not visible from the current viewpoint
  double meanIoU = 0;         ///< mean over the room types present in the ground truth
  int64_t cells = 0, hiddenCells = 0;
};

/// The scores of the cells at one Chebyshev distance `ring` from the agent's own cell (ring 0:
/// that cell; ring k lies k cells away, k · cell size metres). `slots` counts every cell of
/// the ring at every step scored, known or not; metrics.cells the known ones among them.
struct LocalityRing {
  int32_t ring = 0;
  int64_t slots = 0;
  LocalityMetrics predictor, priorOnly, visibleOnly;
  double knownShare() const { return slots > 0 ? static_cast<double>(predictor.cells) / static_cast<double>(slots) : 0.0; }
};

/// The predictor along one path of the split, both start headings pooled: the ids of the
/// episodes that share the path (R2R path_id; an instruction id is "<id>_<k>"), its scan, and
/// its known cells (hidden ones: not visible from where the agent stands) and how many of them
/// the predictor got right.
struct LocalityPathScore {
  std::vector<std::string> ids;
  std::string scan;
  int64_t steps = 0, cells = 0, correct = 0, hiddenCells = 0, hiddenCorrect = 0;
};

struct LocalityEvalReport {
  std::string split;
  int64_t trajectories = 0, steps = 0;
  LocalityMetrics predictor, priorOnly, visibleOnly;
  LocalityMetrics priorTrueRoom;  ///< prior-only given the true current room type
  /// The predictor and the two references ring by ring, nearest first (grid / 2 + 1 rings):
  /// where the map is known and how the predictor's quality falls with distance.
  std::vector<LocalityRing> byRing;
  /// Per path of the split, in the episodes file's order (evaluateLocalityPredictor only; not in
  /// toJson()): which episodes get a good map and which a poor one.
  std::vector<LocalityPathScore> byPath;
  /// The ground-truth rule scored against (evaluateLocalityPredictor); not in toJson().
  knowledge::LabelRule labels = knowledge::LabelRule::kNearest;
  io::Json toJson() const;
};

using LocalityProgressFn = std::function<void(const std::string&)>;

/// Trains into `runDir` (created). `features`: a feature store file (.hdf5/.h5/.tsv) with depth
/// summaries. With `resume`, continues the run in `runDir` (its config.json wins over
/// `config`, except that a larger config.epochs extends the run). Returns the best val_unseen report. Throws Error for bad input, naming the file.
LocalityEvalReport trainLocalityPredictor(const std::filesystem::path& root,
                                          const std::filesystem::path& features,
                                          const std::filesystem::path& runDir,
                                          const LocalityTrainConfig& config, bool resume,
                                          const LocalityProgressFn& progress = {});

/// Scores best.pt of `runDir` on `split` of `root` (the features file recorded in the run
/// unless `features` is given), against ground truth by the run's label rule unless `labels`
/// names another.
LocalityEvalReport evaluateLocalityPredictor(const std::filesystem::path& root,
                                             const std::filesystem::path& runDir,
                                             const std::string& split,
                                             const std::filesystem::path& features = {},
                                             std::optional<knowledge::LabelRule> labels = std::nullopt);

/// Draws the prediction of best.pt at one viewpoint and heading (a first step: no history)
/// next to its ground truth into `png`.
void showLocalityPrediction(const std::filesystem::path& root, const std::filesystem::path& runDir,
                            const std::string& scan, const std::string& viewpoint, double headingRad,
                            const std::filesystem::path& png,
                            const std::filesystem::path& features = {});

/// The predictor's shape for a run of `config` on features of size `featureDim`.
models::LocalityPredictorOptions localityPredictorOptions(const LocalityTrainConfig& config, int64_t featureDim);

}  // namespace winnav::train
