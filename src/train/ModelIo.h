#pragma once
// Internal to winnav_train: the one place that loads a saved ViewCnn (with its JSON sidecar)
// and packs rendered views the way the network was trained, shared by CnnTrainer and
// RoomClassifier.
#include <cstdint>
#include <filesystem>

#include "winnav/models/ViewCnn.h"
#include "winnav/world/Renderer.h"

namespace winnav::train::detail {

struct SavedModel {
  models::ViewCnn net{nullptr};  ///< in eval mode
  int32_t imageWidth = 0, imageHeight = 0;
};

/// Loads `modelPath` and `modelPath.json`; throws Error naming the file and field.
SavedModel loadSavedModel(const std::filesystem::path& modelPath);

/// Area-downsamples one rendered view to w×h and writes 4 uint8 channels (R, G, B, depth / 10 m
/// clipped to [0, 1]) per pixel at `dst` ([h, w, 4]).
void packViewForModel(const world::ViewImage& view, int32_t w, int32_t h, uint8_t* dst);

}  // namespace winnav::train::detail
