#pragma once
/// Room type of a whole panorama from a trained ViewCnn (CnnTrainer.h): the rule of
/// evaluateViewCnn's panoramaRoomAccuracy, i.e. the argmax over room classes of the mean
/// softmax of the 12 horizon views (view indices 12..23), each downsampled to the model's
/// image size with the CnnTrainer image pipeline (area averaging; R, G, B / 255 and depth / 10 m
/// clipped to [0, 1]). The model is loaded once; classification is batched over panoramas.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "winnav/world/Renderer.h"

namespace winnav::train {

class RoomClassifier {
 public:
  /// Loads `modelPath` and its `.json` sidecar. Throws Error naming the file when either is
  /// missing or is not a 4-channel, 30-room ViewCnn. `threads`: LibTorch intra-op threads.
  static RoomClassifier load(const std::filesystem::path& modelPath, int32_t threads = 2);

  /// (region code of roomTypeCodes(), mean softmax probability of that class in [0, 1]) of one
  /// panorama of 36 views (view index order, all the same size: the model's size or a multiple
  /// of it). Throws Error for a count other than 36 or empty views.
  std::pair<std::string, double> classify(const std::vector<world::ViewImage>& views36) const;
  /// One result per panorama, in order; up to 21 panoramas (252 views) per forward.
  std::vector<std::pair<std::string, double>> classifyBatch(
      const std::vector<std::vector<world::ViewImage>>& panoramas) const;

  int32_t imageWidth() const;
  int32_t imageHeight() const;

  struct Impl;  ///< the module and its image size (RoomClassifier.cpp)

 private:
  explicit RoomClassifier(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<Impl> impl_;
};

}  // namespace winnav::train
