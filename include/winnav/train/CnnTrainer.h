#pragma once
/// Training and use of the rendered-view CNN (SPEC section 7 (b), procedural worlds only): views
/// of the train houses are rendered in memory, labelled with the room type they look into and
/// the mpcat40 objects they see, and a models::ViewCnn learns both; its penultimate layer is
/// then the view feature of a feature store.
///
/// Image pipeline (training, evaluation, features alike): a view is rendered at
/// 2·imageWidth × 2·imageHeight (160×120 for the default 80×60), downsampled 2× by area
/// averaging and fed as 4 channels: R, G, B / 255 and depth (metres) / 10 clipped to [0, 1]
/// (each held as uint8 in memory, so depth is quantised to 10 m / 255 ≈ 4 cm).
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "winnav/core/Fields.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/world/House.h"
#include "winnav/world/SceneGraph.h"

namespace winnav::train {

// The room head's classes are the room types of core/RoomTypes.h (roomTypeCodes() order), the
// object head's the mpcat40 categories (mpcat40Names() order).

/// Training targets of the 36 views of one viewpoint.
struct ViewLabels {
  /// Room class of view ix (index into roomTypeCodes()), or −1 when the camera is outside
  /// every room. Rule: follow the view's horizontal centre ray (its heading, elevation ignored)
  /// from the camera in 5 cm steps through the floor plan; a step may only go from one room to
  /// another through a door opening joining them (world::segmentClear without furniture:
  /// furniture and objects do not stop the ray, walls do, outside doors end it). The label is
  /// the type of the room containing the last point before the first wall hit, so a view
  /// facing its own wall gets its own room and a view through an open door gets the room
  /// behind the door (or the one behind that, and so on).
  std::array<int32_t, 36> roomClass{};
  /// [36][42] multi-hot: 1 where an object of that mpcat40 class is visible in the view
  /// (world::objectsSeenFrom) with a 640×480 box of at least 1 % of the image area.
  std::array<std::array<uint8_t, kNumObjectCategories>, 36> objects{};
};

/// Labels of the 36 views of `vp` (rule above). Objects whose category is not an mpcat40 name
/// are ignored.
ViewLabels labelViews(const world::House& house, const world::SceneViewpoint& vp,
                      const world::SceneConfig& scene = {});
/// Room class of the single view `viewIndex` (0..35) of `vp`; rule of ViewLabels::roomClass.
int32_t viewRoomClass(const world::House& house, const world::SceneViewpoint& vp,
                      int32_t viewIndex);

/// Settings of trainViewCnn; saved into the model's JSON sidecar.
struct CnnTrainConfig {
  /// The defaults are the best measured on the default world (2 CPU cores): 9 epochs give
  /// 86.2 % val_unseen panorama accuracy in ~3 min (7 epochs: 84.7 %).
  int32_t epochs = 9;
  int32_t batchSize = 64;
  double lr = 2e-3;          ///< AdamW peak learning rate (cosine decay to 5 % over the run)
  double weightDecay = 1e-4;
  int32_t imageWidth = 80, imageHeight = 60;  ///< views are rendered at 160x120 and downsampled 2x
  /// Horizon views per training viewpoint, evenly spaced in heading (1..12); evaluation always
  /// uses the 12 horizon views.
  int32_t viewsPerViewpoint = 12;
  int32_t maxTrainHouses = 0;  ///< 0: all train houses, else the first N in scans order
  bool flipAugment = true;     ///< mirror half of each batch left-right
  uint64_t seed = 0;           ///< torch::manual_seed: same config, same model
  int32_t threads = 2;         ///< LibTorch intra-op and rendering threads
  /// Network shape (models::ViewCnnOptions of the same name).
  /// Width 16 with a stride-2 stem trains in ~2 min on 2 cores and generalises to unseen
  /// houses as well as wider networks did (measured: width 24, 10 epochs: 84.5 % vs 85.0 %).
  int64_t width = 16, featureDim = 128, numBlocks = 4, stemStride = 2;
  double dropout = 0.0;

  /// Every field once: its JSON name (the model sidecar's "train" object), help and range.
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("epochs", "epochs").flag("--epochs").in(1, 10000), c.epochs);
    visit(Field("batchSize", "views per batch").in(1, 65536), c.batchSize);
    visit(Field("lr", "AdamW peak learning rate").above(0).below(1), c.lr);
    visit(Field("weightDecay", "AdamW weight decay").atLeast(0), c.weightDecay);
    visit(Field("imageWidth", "network input width, pixels").in(4, 1024), c.imageWidth);
    visit(Field("imageHeight", "network input height, pixels").in(4, 1024), c.imageHeight);
    visit(Field("viewsPerViewpoint", "horizon views per training viewpoint").in(1, 12), c.viewsPerViewpoint);
    visit(Field("maxTrainHouses", "use only the first N train houses (0: all)").atLeast(0), c.maxTrainHouses);
    visit(Field("flipAugment", "mirror half of each batch"), c.flipAugment);
    visit(Field("seed", "seed").flag("--seed"), c.seed);
    visit(Field("threads", "LibTorch and rendering threads").in(1, 256), c.threads);
    visit(Field("width", "network width").atLeast(1), c.width);
    visit(Field("featureDim", "feature size").atLeast(1), c.featureDim);
    visit(Field("numBlocks", "residual blocks").in(1, 8), c.numBlocks);
    visit(Field("stemStride", "stride of the first convolution").atLeast(1), c.stemStride);
    visit(Field("dropout", "dropout before the heads").inOpen(0, 1), c.dropout);
  }
  /// Throws Error naming the field for a value out of range.
  void validate() const;
};

/// Quality of a trained CNN on the 12 horizon views of every viewpoint of one split.
struct CnnEvalReport {
  double viewRoomAccuracy = 0;  ///< argmax room logits == ViewLabels::roomClass, over views
  /// Room type of a whole panorama = argmax of the mean softmax over its 12 horizon views,
  /// against the viewpoint's own room label (regions/vp2room_label.json).
  double panoramaRoomAccuracy = 0;
  double objectMap = 0;  ///< mean over classes present (≥ 1 positive view) of average precision
  double viewRoomMajorityRate = 0;  ///< share of the most frequent view room class (chance)
  int64_t views = 0;
  int64_t panoramas = 0;
};

using ProgressFn = std::function<void(const std::string&)>;

/// Trains a ViewCnn on the train houses of the dataset root (scans of R2R/R2R_train.json; the
/// world must have houses/<scan>.json) and evaluates it on val_unseen (R2R_val_unseen.json)
/// after every epoch. Writes `modelOut` (torch::save of the module), `modelOut`.json (options,
/// config, class tables), `modelOut`.curve.csv (epoch,train_loss,val_unseen_view_accuracy) and
/// `modelOut`.curve.png. `progress` (may be empty) gets a line per epoch and progress-bar lines
/// within epochs. Returns the final val_unseen report (all zero when the split has no viewpoint).
/// Throws Error for a bad config, a missing file, or a world without train viewpoints.
CnnEvalReport trainViewCnn(const std::filesystem::path& root, const CnnTrainConfig& config,
                           const std::filesystem::path& modelOut, const ProgressFn& progress = {});

/// Evaluates a saved model (its .json sidecar must lie next to it) on the houses of `split`
/// (scans of R2R/R2R_<split>.json). Throws Error naming the file when something is missing.
CnnEvalReport evaluateViewCnn(const std::filesystem::path& root,
                              const std::filesystem::path& modelPath, const std::string& split,
                              int32_t threads = 2);

/// CNN features of every viewpoint of every scan of connectivity/scans.txt: key
/// "<scan>_<viewpoint>" → [36, featureDim] view features (standard view order) and, as depth
/// summary, the median rendered depth (metres, 0 = sky) of the centre 5×5 pixels of each view
/// at the render size.
std::unique_ptr<features::InMemoryStore> buildCnnFeatures(const std::filesystem::path& root,
                                                          const std::filesystem::path& modelPath,
                                                          const ProgressFn& progress = {},
                                                          int32_t threads = 2);

/// Views per second of batched feature extraction (eval mode, no grad, `batch` views per
/// forward; rendering excluded) on views of the root's first scan.
double benchCnnViewsPerSecond(const std::filesystem::path& root,
                              const std::filesystem::path& modelPath, int32_t batch,
                              int32_t threads = 2);

}  // namespace winnav::train
