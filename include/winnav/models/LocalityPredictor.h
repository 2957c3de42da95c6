#pragma once
/// The Locality Predictor (paper III-D, SPEC section 9): from the 12 horizon view features of
/// a panorama, their depths and the agent's heading, predict the room type of every cell of
/// the egocentric g×g Locality Map, including the cells the agent cannot see.
///
///  1. Egocentric mapper (no parameters but the feature projection): each horizon view k faces
///     heading k·30° (world frame, from +y towards +x). Its feature, projected to mapChannels by
///     a linear layer and a ReLU, is written into every cell whose centre lies inside the view's
///     sector (|angle to the view's centre ray| ≤ sectorHalfWidthRad) no farther than the view's
///     depth: the cells its rays cross up to the depth (inverse projective mapping on the
///     ground plane). Where several views land in one cell the channel-wise maximum wins (as
///     MapNet resolves collisions over height). The centre cell (the agent's own) is seen by
///     every view with a depth. M_t = [projected channels; visibility] per cell.
///  2. Map decoder: m_t = [M_{t−1}; M_t] W_M (both maps flattened), h_t = LSTM([m_t; â_{t−1}],
///     h_{t−1}) with â the embedding of the previous action ([cos, sin] of the move's heading
///     relative to the agent's previous heading, and a start flag), and per-cell logits
///     W_out h_t plus a per-cell linear read of M_t (a skip connection: what is seen is not
///     forgotten by the bottleneck). p_{M,t} = softmax over numClasses per cell.
///  3. A visible-only probe (the reference of the evaluation): a per-cell linear read of the
///     detached M_t, trained on visible cells only; it never changes the predictor.
///
/// Cell layout is the Locality Map's (knowledge/LocalityMap.h): row 0 is the farthest row
/// ahead, column 0 the leftmost; cell index = row·g + col. Classes: 0..29 room types, 30 none.
/// Tensors only: no file formats, no datasets.
#include <cstdint>
#include <torch/torch.h>

#include "winnav/core/Angles.h"
#include "winnav/core/Fields.h"

namespace winnav::models {

struct LocalityPredictorOptions {
  int64_t grid = 5;           ///< g, odd
  double cellM = 0.5;         ///< s, metres
  int64_t featureDim = 128;   ///< D of the view features
  int64_t mapChannels = 32;   ///< C, projected feature channels per cell
  int64_t decoderDim = 256;   ///< size of m_t
  int64_t hiddenDim = 256;    ///< LSTM state
  int64_t actionDim = 16;     ///< size of â
  int64_t numClasses = 31;    ///< 30 room types + none
  double sectorHalfWidthRad = 0.5235987755982988;  ///< 30°: neighbouring views overlap
  double dropout = 0.1;
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("grid", "cells per side (odd)").in(1, 63), c.grid);
    visit(Field("cellM", "cell side, metres").above(0), c.cellM);
    visit(Field("featureDim", "view feature size").atLeast(1), c.featureDim);
    visit(Field("mapChannels", "projected feature channels per cell").atLeast(1), c.mapChannels);
    visit(Field("decoderDim", "size of the map code").atLeast(1), c.decoderDim);
    visit(Field("hiddenDim", "LSTM state").atLeast(1), c.hiddenDim);
    visit(Field("actionDim", "action embedding").atLeast(1), c.actionDim);
    visit(Field("numClasses", "map classes").atLeast(2), c.numClasses);
    visit(Field("sectorHalfWidthRad", "half width of a view's sector, radians").above(0).atMost(kPi),
          c.sectorHalfWidthRad);
    visit(Field("dropout", "dropout").inOpen(0, 1), c.dropout);
  }
  /// Throws winnav::Error naming the field.
  void validate() const;
};

/// Recurrent state of a batch: LSTM (h, c) [B, hiddenDim] and the previous map
/// [B, g·g, C + 1].
struct LocalityState {
  torch::Tensor h, c, prevMap;
};

struct LocalityStep {
  torch::Tensor logits;       ///< [B, g·g, numClasses]
  torch::Tensor probeLogits;  ///< [B, g·g, numClasses], the visible-only probe
  torch::Tensor visible;      ///< [B, g·g] bool, cells M_t covers
  torch::Tensor map;          ///< [B, g·g, C + 1], M_t
};

class LocalityPredictorImpl : public torch::nn::Module {
 public:
  explicit LocalityPredictorImpl(const LocalityPredictorOptions& options);

  /// Zero state for a batch of `batch` (float32 on the CPU unless `options` say otherwise).
  LocalityState initialState(int64_t batch, torch::TensorOptions options = torch::kFloat32) const;

  /// The egocentric mapper alone. features [B, 12, D] float (horizon views in heading order),
  /// depthM [B, 12] (metres; ≤ 0 = unknown: the view projects nothing), headingRad [B].
  /// Returns (M_t [B, g·g, C + 1], visible [B, g·g] bool).
  std::pair<torch::Tensor, torch::Tensor> project(const torch::Tensor& features,
                                                  const torch::Tensor& depthM,
                                                  const torch::Tensor& headingRad);

  /// Which views cover which cells: [B, 12, g·g] bool (no features needed).
  torch::Tensor coverage(const torch::Tensor& depthM, const torch::Tensor& headingRad) const;

  /// One step. action [B, 3] = (cos, sin of the previous move's relative heading, start flag).
  /// `state` is read and replaced by the new state.
  LocalityStep step(const torch::Tensor& features, const torch::Tensor& depthM,
                    const torch::Tensor& headingRad, const torch::Tensor& action,
                    LocalityState& state);

  const LocalityPredictorOptions& options() const { return options_; }

 private:
  LocalityPredictorOptions options_;
  torch::Tensor cellRange_, cellAngle_;  // [g·g] buffers: distance (m), egocentric angle (rad)
  torch::nn::Linear featureProj_{nullptr}, decoder_{nullptr}, actionEmbed_{nullptr};
  torch::nn::LSTMCell lstm_{nullptr};
  torch::nn::Linear out_{nullptr}, skip_{nullptr}, probe_{nullptr};
  torch::nn::Dropout drop_{nullptr};
};
TORCH_MODULE(LocalityPredictor);

/// Cross-entropy summed over cells (paper eq. 7), averaged over the rows of `rowMask`.
/// logits [N, cells, K], target [N, cells] int64 with −100 = unknown (ignored), rowMask [N]
/// bool (padding rows excluded).
torch::Tensor localityLoss(const torch::Tensor& logits, const torch::Tensor& target,
                           const torch::Tensor& rowMask);

}  // namespace winnav::models
