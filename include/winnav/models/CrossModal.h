#pragma once
/// The cross-modal layer of HAMT / TD-STP (anchors 2.2, 2.4): text and visual tokens first
/// attend to each other (one cross-attention module shared by both directions, both computed
/// from the layer's inputs), then each stream runs self-attention and a feed-forward block.
/// The visual self-attention takes a 2-D mask, which is where TD-STP's connectivity mask on
/// history tokens goes (see historyConnectivityMask). Tensors only.
#include <cstdint>
#include <torch/torch.h>

#include "winnav/models/TextEncoder.h"

namespace winnav::models {

/// One side's query, key and value projections of a CrossAttention, split into heads
/// ([B, heads, L, d] each). Computed once where that side is the same at every call, as the
/// instruction is at every step of an episode (NavAgent's reused text projections).
struct HeadProjections {
  torch::Tensor query, key, value;
  bool defined() const { return key.defined(); }
  /// The rows `index` [B'] (int64) of the batch, the first `length` tokens of each.
  HeadProjections rows(const torch::Tensor& index, int64_t length) const;
};

/// Multi-head attention of queries x [B, Lq, H] over keys/values y [B, Lk, H]; `additive` is
/// broadcastable to [B, Lq, Lk] (0 = attend, −1e4 = blocked).
class CrossAttentionImpl : public torch::nn::Module {
 public:
  CrossAttentionImpl(int64_t hidden, int64_t heads, double dropout, double eps);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& additive);
  /// The same, with the projections of x (its query) or of y (its key and value) given when
  /// they are defined instead of computed: forward(x, y, a) == forward(x, y, a, project(x),
  /// project(y)) up to float rounding.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& additive,
                        const HeadProjections& xProjected, const HeadProjections& yProjected);
  /// All three projections of x [B, L, H].
  HeadProjections project(const torch::Tensor& x);

 private:
  int64_t heads_;
  torch::nn::Linear query_{nullptr}, key_{nullptr}, value_{nullptr}, out_{nullptr};
  torch::nn::LayerNorm norm_{nullptr};
  FastDropout drop_{nullptr};
};
TORCH_MODULE(CrossAttention);

class CrossModalLayerImpl : public torch::nn::Module {
 public:
  CrossModalLayerImpl(int64_t hidden, int64_t heads, int64_t intermediate, double dropout, double eps = 1e-12);
  /// text [B, Lt, H] with textMask [B, Lt] bool; visual [B, Lv, H] with visualKeyMask [B, Lv]
  /// bool (padding) and visualSelfMask, an additive [B, Lv, Lv] mask for the visual
  /// self-attention (e.g. historyConnectivityMask). Returns (text, visual). With updateText
  /// false the text only serves as keys and values (Recurrent VLN-BERT) and is returned as is,
  /// which halves the cost of a step.
  ///
  /// Two shortcuts that change no result: `textProjected` (when defined) is
  /// projectText(text), computed once by the caller; `textQueries` >= 0 returns the text
  /// stream for its first textQueries tokens only (the last layer, whose text output is read
  /// only at [CLS]; the visual stream is unchanged).
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& text, const torch::Tensor& textMask,
                                                  const torch::Tensor& visual, const torch::Tensor& visualKeyMask,
                                                  const torch::Tensor& visualSelfMask, bool updateText = true,
                                                  const HeadProjections& textProjected = {},
                                                  int64_t textQueries = -1);
  /// The shared cross-attention's projections of the text, for forward's textProjected.
  HeadProjections projectText(const torch::Tensor& text) { return cross_->project(text); }

 private:
  CrossAttention cross_{nullptr};
  EncoderLayer textSelf_{nullptr}, visualSelf_{nullptr};
};
TORCH_MODULE(CrossModalLayer);

/// Additive [B, Lv, Lv] mask of the visual stream: padding keys blocked everywhere, and
/// between history tokens (positions [historyBegin, historyBegin + n)) only pairs with
/// `adjacency` [B, n, n] (bool or 0/1, self-loops included) attend. Other tokens attend freely.
torch::Tensor historyConnectivityMask(const torch::Tensor& visualKeyMask, const torch::Tensor& adjacency,
                                      int64_t historyBegin);

}  // namespace winnav::models
