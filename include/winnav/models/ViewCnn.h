#pragma once
/// A small convolutional encoder of one rendered RGB-D view (SPEC section 7 (b)): a stack of
/// conv-bn-relu-maxpool blocks, global average pooling, a linear layer to the view feature
/// (what feature stores hold) and two heads, room type and object presence, used to train it.
/// Sees tensors only: rendering and labels live in train/CnnTrainer.h.
#include <torch/arg.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/dropout.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <cstdint>

namespace winnav::models {

/// Hyper-parameters of ViewCnn. Channels of block i are width·2^min(i, 2).
struct ViewCnnOptions {
  TORCH_ARG(int64_t, inChannels) = 4;         ///< RGB + depth
  TORCH_ARG(int64_t, featureDim) = 128;       ///< D of the view feature
  TORCH_ARG(int64_t, numRoomTypes) = 30;      ///< Matterport3D region codes
  TORCH_ARG(int64_t, numObjectClasses) = 42;  ///< mpcat40 indices (void .. unlabeled)
  TORCH_ARG(int64_t, width) = 32;             ///< channels of the first block
  TORCH_ARG(int64_t, numBlocks) = 4;          ///< conv-bn-relu-pool blocks, 1..8
  TORCH_ARG(int64_t, stemStride) = 1;         ///< stride of the first conv (2 halves its cost)
  TORCH_ARG(double, dropout) = 0.0;           ///< on the feature, before the heads (training only)
};

/// Outputs of ViewCnn::forward for a batch of B views.
struct ViewCnnOutput {
  torch::Tensor features;      ///< [B, featureDim] float, ≥ 0 (ReLU), the penultimate layer
  torch::Tensor roomLogits;    ///< [B, numRoomTypes] unnormalised (softmax for probabilities)
  torch::Tensor objectLogits;  ///< [B, numObjectClasses] unnormalised (sigmoid per class)
};

class ViewCnnImpl : public torch::nn::Module {
 public:
  /// Throws c10::Error (TORCH_CHECK) for non-positive sizes or numBlocks outside 1..8.
  explicit ViewCnnImpl(const ViewCnnOptions& options = {});

  /// @param x [B, inChannels, H, W] float (any floating dtype the module was moved to); for the
  ///   default 4 channels: R, G, B in [0, 1] and depth in metres / 10 clipped to [0, 1].
  ///   Any H, W ≥ 1 (pooling is skipped once a side is below 2).
  /// @return features [B, featureDim], room logits [B, numRoomTypes], object logits
  ///   [B, numObjectClasses]. Throws c10::Error for a wrong rank or channel count.
  ViewCnnOutput forward(const torch::Tensor& x);

  /// Only the view features [B, featureDim] (skips the heads).
  torch::Tensor encode(const torch::Tensor& x);

  const ViewCnnOptions& options() const { return options_; }

 private:
  ViewCnnOptions options_;
  torch::nn::ModuleList convs_{nullptr};
  torch::nn::ModuleList norms_{nullptr};
  torch::nn::Linear feature_{nullptr};
  torch::nn::Dropout dropout_{nullptr};
  torch::nn::Linear roomHead_{nullptr};
  torch::nn::Linear objectHead_{nullptr};
};
TORCH_MODULE(ViewCnn);

}  // namespace winnav::models
