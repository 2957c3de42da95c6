#include "winnav/models/LocalityPredictor.h"

#include <cmath>

#include "winnav/core/Angles.h"
#include "winnav/core/EgoGrid.h"
#include "winnav/core/Error.h"
#include "winnav/core/ViewGrid.h"

namespace winnav::models {

namespace {
constexpr int64_t kHorizonViews = kHeadingCount;
}  // namespace

void LocalityPredictorOptions::validate() const {
  validateFields(*this, "LocalityPredictorOptions");
  WINNAV_CHECK(grid % 2 == 1, "LocalityPredictorOptions: grid must be odd in 1..63, got ", grid);
}

LocalityPredictorImpl::LocalityPredictorImpl(const LocalityPredictorOptions& options) : options_(options) {
  options_.validate();
  const int64_t g = options_.grid, cells = g * g;
  const EgoGrid grid{static_cast<int32_t>(g), options_.cellM};
  std::vector<float> range(cells), angle(cells);
  for (int32_t r = 0; r < grid.grid; ++r) {
    for (int32_t c = 0; c < grid.grid; ++c) {
      range[r * g + c] = static_cast<float>(grid.rangeM(r, c));
      angle[r * g + c] = static_cast<float>(grid.bearingRad(r, c));
    }
  }
  cellRange_ = register_buffer("cell_range", torch::tensor(range));
  cellAngle_ = register_buffer("cell_angle", torch::tensor(angle));
  const int64_t mapDim = options_.mapChannels + 1;
  featureProj_ = register_module("feature_proj", torch::nn::Linear(options_.featureDim, options_.mapChannels));
  decoder_ = register_module("decoder", torch::nn::Linear(2 * cells * mapDim, options_.decoderDim));
  actionEmbed_ = register_module("action_embed", torch::nn::Linear(3, options_.actionDim));
  lstm_ = register_module("lstm", torch::nn::LSTMCell(options_.decoderDim + options_.actionDim, options_.hiddenDim));
  out_ = register_module("out", torch::nn::Linear(options_.hiddenDim, cells * options_.numClasses));
  skip_ = register_module("skip", torch::nn::Linear(mapDim, options_.numClasses));
  probe_ = register_module("probe", torch::nn::Linear(mapDim, options_.numClasses));
  drop_ = register_module("drop", torch::nn::Dropout(options_.dropout));
}

LocalityState LocalityPredictorImpl::initialState(int64_t batch, torch::TensorOptions f) const {
  const int64_t cells = options_.grid * options_.grid;
  return {torch::zeros({batch, options_.hiddenDim}, f), torch::zeros({batch, options_.hiddenDim}, f),
          torch::zeros({batch, cells, options_.mapChannels + 1}, f)};
}

torch::Tensor LocalityPredictorImpl::coverage(const torch::Tensor& depthM, const torch::Tensor& headingRad) const {
  WINNAV_CHECK(depthM.dim() == 2 && depthM.size(1) == kHorizonViews, "LocalityPredictor: depthM must be [B, 12]");
  WINNAV_CHECK(headingRad.dim() == 1 && headingRad.size(0) == depthM.size(0),
               "LocalityPredictor: headingRad must be [B]");
  const auto f = depthM.options().dtype(torch::kFloat32);
  // Egocentric angle of each view's centre ray: its world heading minus the agent's.
  const torch::Tensor viewHeading = torch::arange(kHorizonViews, f) * kViewIncrementRad;             // [12]
  const torch::Tensor rel = viewHeading.unsqueeze(0) - headingRad.to(torch::kFloat32).unsqueeze(1);  // [B, 12]
  torch::Tensor diff = cellAngle_.view({1, 1, -1}) - rel.unsqueeze(2);                         // [B, 12, cells]
  diff = torch::remainder(diff + kPi, kTwoPi) - kPi;
  const torch::Tensor depth = depthM.to(torch::kFloat32).unsqueeze(2);                         // [B, 12, 1]
  const torch::Tensor range = cellRange_.view({1, 1, -1});
  const torch::Tensor inSector = diff.abs() <= options_.sectorHalfWidthRad + 1e-6;
  const torch::Tensor centre = range < 1e-6;
  return (inSector | centre) & (range <= depth) & (depth > 0);
}

std::pair<torch::Tensor, torch::Tensor> LocalityPredictorImpl::project(const torch::Tensor& features,
                                                                       const torch::Tensor& depthM,
                                                                       const torch::Tensor& headingRad) {
  WINNAV_CHECK(features.dim() == 3 && features.size(1) == kHorizonViews && features.size(2) == options_.featureDim,
               "LocalityPredictor: features must be [B, 12, ", options_.featureDim, "]");
  const torch::Tensor cover = coverage(depthM, headingRad);                                    // [B, 12, cells]
  const torch::Tensor projected = torch::relu(featureProj_(features));                        // [B, 12, C] >= 0
  // Max over the views landing in a cell; 0 where none does (values are >= 0).
  const torch::Tensor spread = projected.unsqueeze(2) * cover.unsqueeze(3).to(projected.dtype());  // [B,12,cells,C]
  const torch::Tensor pooled = std::get<0>(spread.max(1));                                     // [B, cells, C]
  const torch::Tensor visible = cover.any(1);                                                  // [B, cells]
  const torch::Tensor map = torch::cat({pooled, visible.unsqueeze(2).to(pooled.dtype())}, 2);
  return {map, visible};
}

LocalityStep LocalityPredictorImpl::step(const torch::Tensor& features, const torch::Tensor& depthM,
                                         const torch::Tensor& headingRad, const torch::Tensor& action,
                                         LocalityState& state) {
  const int64_t batch = features.size(0), cells = options_.grid * options_.grid;
  WINNAV_CHECK(action.dim() == 2 && action.size(0) == batch && action.size(1) == 3,
               "LocalityPredictor: action must be [B, 3]");
  WINNAV_CHECK(state.prevMap.defined() && state.prevMap.size(0) == batch,
               "LocalityPredictor: state of another batch size (use initialState)");
  auto [map, visible] = project(features, depthM, headingRad);
  const torch::Tensor both = torch::cat({state.prevMap.reshape({batch, -1}), map.reshape({batch, -1})}, 1);
  const torch::Tensor m = drop_(decoder_(both));
  const torch::Tensor a = actionEmbed_(action.to(features.dtype()));
  auto [h, c] = lstm_(torch::cat({m, a}, 1), std::make_tuple(state.h, state.c));
  LocalityStep out;
  out.logits = out_(drop_(h)).view({batch, cells, options_.numClasses}) + skip_(map);
  out.probeLogits = probe_(map.detach());
  out.visible = visible;
  out.map = map;
  state = {h, c, map};
  return out;
}

torch::Tensor localityLoss(const torch::Tensor& logits, const torch::Tensor& target, const torch::Tensor& rowMask) {
  const int64_t n = logits.size(0), cells = logits.size(1), k = logits.size(2);
  const torch::Tensor perCell =
      torch::nn::functional::cross_entropy(logits.reshape({n * cells, k}), target.reshape({n * cells}),
                                           torch::nn::functional::CrossEntropyFuncOptions()
                                               .ignore_index(-100)
                                               .reduction(torch::kNone))
          .view({n, cells});
  const torch::Tensor rows = rowMask.to(perCell.dtype());
  return (perCell.sum(1) * rows).sum() / rows.sum().clamp_min(1.0);
}

}  // namespace winnav::models
