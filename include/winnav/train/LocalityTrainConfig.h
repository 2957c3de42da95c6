#pragma once
/// The configuration of one Locality Predictor run (`winnav locality train`), declared once:
/// fields() drives validation, config.json and the CLI flags. No LibTorch here.
#include <cstdint>
#include <filesystem>
#include <string>

#include "winnav/core/Fields.h"
#include "winnav/io/JsonReader.h"
#include "winnav/knowledge/LocalityMap.h"

namespace winnav::train {

struct LocalityTrainConfig {
  int32_t grid = 5;
  double cellM = 0.5;
  knowledge::LabelRule labels = knowledge::LabelRule::kNearest;  ///< Matterport3D ground truth
  int32_t epochs = 10;
  int32_t batchSize = 32;       ///< trajectories per batch
  double lr = 1e-3;             ///< AdamW
  double weightDecay = 1e-4;
  double gradClip = 5.0;        ///< max gradient norm
  int32_t headingsPerPath = 2;  ///< start headings per train path and epoch (the first: R2R's)
  double perturbProb = 0.25;    ///< per step of a perturbed trajectory: go to a random neighbour
  int32_t patience = 3;         ///< epochs without a better val_unseen mIoU before stopping
  int64_t mapChannels = 32, decoderDim = 256, hiddenDim = 256, actionDim = 16;
  double dropout = 0.1;
  int32_t maxTrainPaths = 0;  ///< 0: all R2R train paths, else the first N
  int32_t maxEvalPaths = 0;   ///< 0: all paths of the evaluated split, else the first N
  uint64_t seed = 0;
  int32_t threads = 2;
  /// A predictor's best.pt or last.pt to start from (same grid, sizes and feature dimension;
  /// e.g. one trained on procedural houses, fine-tuned on Matterport3D); empty: fresh weights.
  std::filesystem::path init;

  /// Every field once: its JSON name, help, CLI flag and range (the grid must also be odd).
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("grid", "locality map cells per side (odd)").flag("--grid").in(1, 63), c.grid);
    visit(Field("cellM", "cell side, metres").flag("--cell").above(0).atMost(10), c.cellM);
    visit(Field("labels", "Matterport3D ground truth: nearest (the nearest labelled viewpoint) or extent (room "
                          "extents from viewpoints and REVERIE objects, then nearest)")
              .flag("--labels")
              .addedLater(),
          c.labels);
    visit(Field("epochs", "epochs").flag("--epochs").atLeast(1), c.epochs);
    visit(Field("batchSize", "trajectories per batch").flag("--batch").atLeast(1), c.batchSize);
    visit(Field("lr", "AdamW learning rate").flag("--lr").above(0), c.lr);
    visit(Field("weightDecay", "AdamW weight decay").flag("--weight-decay").atLeast(0), c.weightDecay);
    visit(Field("gradClip", "maximum gradient norm").flag("--grad-clip").above(0), c.gradClip);
    visit(Field("headingsPerPath", "start headings per train path and epoch").flag("--headings").in(1, 12),
          c.headingsPerPath);
    visit(Field("perturbProb", "per step of a perturbed trajectory: the chance of a random neighbour")
              .flag("--perturb")
              .in(0, 1),
          c.perturbProb);
    visit(Field("patience", "epochs without a better val_unseen mIoU before stopping").flag("--patience").atLeast(1),
          c.patience);
    visit(Field("mapChannels", "channels of the projected map").flag("--map-channels").atLeast(1), c.mapChannels);
    visit(Field("decoderDim", "map decoder size").flag("--decoder").atLeast(1), c.decoderDim);
    visit(Field("hiddenDim", "LSTM state size").flag("--hidden").atLeast(1), c.hiddenDim);
    visit(Field("actionDim", "previous-move embedding size").flag("--action-dim").atLeast(1), c.actionDim);
    visit(Field("dropout", "dropout").flag("--dropout").inOpen(0, 1), c.dropout);
    visit(Field("maxTrainPaths", "use only the first N train paths (0: all)").flag("--max-train-paths").atLeast(0),
          c.maxTrainPaths);
    visit(Field("maxEvalPaths", "evaluate on the first N paths (0: all)").flag("--max-eval-paths").atLeast(0),
          c.maxEvalPaths);
    visit(Field("seed", "seed").flag("--seed"), c.seed);
    visit(Field("threads", "LibTorch threads").flag("--threads").atLeast(1), c.threads);
    visit(Field("init", "start from this predictor (a run's best.pt or last.pt: same grid, sizes and feature "
                        "dimension; the optimizer starts fresh)")
              .flag("--init")
              .addedLater(),
          c.init);
  }

  /// Throws Error naming the field.
  void validate() const;
  io::Json toJson() const;
  /// Reads toJson()'s output; throws Error naming the file and field.
  static LocalityTrainConfig fromJson(const io::Json& j, const std::string& file);
};

}  // namespace winnav::train
