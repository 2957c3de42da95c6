#include "winnav/models/ViewCnn.h"

#include <torch/nn/functional/pooling.h>

#include <algorithm>

namespace winnav::models {

ViewCnnImpl::ViewCnnImpl(const ViewCnnOptions& options) : options_(options) {
  TORCH_CHECK(options.inChannels() > 0 && options.featureDim() > 0 &&
                  options.numRoomTypes() > 0 && options.numObjectClasses() > 0 &&
                  options.width() > 0 && options.stemStride() >= 1,
              "ViewCnn: sizes must be positive");
  TORCH_CHECK(options.numBlocks() >= 1 && options.numBlocks() <= 8,
              "ViewCnn: numBlocks must be in 1..8, got ", options.numBlocks());
  TORCH_CHECK(options.dropout() >= 0 && options.dropout() < 1, "ViewCnn: dropout must be in [0, 1)");
  convs_ = register_module("convs", torch::nn::ModuleList());
  norms_ = register_module("norms", torch::nn::ModuleList());
  int64_t in = options.inChannels();
  for (int64_t i = 0; i < options.numBlocks(); ++i) {
    const int64_t out = options.width() << std::min<int64_t>(i, 2);
    // No conv bias: the batch norm that follows has its own shift.
    convs_->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3)
                                            .padding(1)
                                            .stride(i == 0 ? options.stemStride() : 1)
                                            .bias(false)));
    norms_->push_back(torch::nn::BatchNorm2d(out));
    in = out;
  }
  feature_ = register_module("feature", torch::nn::Linear(in, options.featureDim()));
  dropout_ = register_module("dropout", torch::nn::Dropout(options.dropout()));
  roomHead_ = register_module("roomHead", torch::nn::Linear(options.featureDim(),
                                                            options.numRoomTypes()));
  objectHead_ = register_module("objectHead", torch::nn::Linear(options.featureDim(),
                                                                options.numObjectClasses()));
}

torch::Tensor ViewCnnImpl::encode(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() == 4 && x.size(1) == options_.inChannels(),
              "ViewCnn: input must be [B, ", options_.inChannels(), ", H, W], got ", x.sizes());
  torch::Tensor h = x;
  for (size_t i = 0; i < convs_->size(); ++i) {
    h = convs_[i]->as<torch::nn::Conv2d>()->forward(h);
    h = torch::relu(norms_[i]->as<torch::nn::BatchNorm2d>()->forward(h));
    if (h.size(2) >= 2 && h.size(3) >= 2) h = torch::max_pool2d(h, {2, 2});
  }
  h = h.mean({2, 3});
  return torch::relu(feature_->forward(h));
}

ViewCnnOutput ViewCnnImpl::forward(const torch::Tensor& x) {
  ViewCnnOutput out;
  out.features = encode(x);
  const torch::Tensor f = dropout_->forward(out.features);
  out.roomLogits = roomHead_->forward(f);
  out.objectLogits = objectHead_->forward(f);
  return out;
}

}  // namespace winnav::models
