#include "winnav/models/CrossModal.h"

#include <algorithm>
#include <cmath>

#include "winnav/core/Error.h"

namespace winnav::models {

CrossAttentionImpl::CrossAttentionImpl(int64_t hidden, int64_t heads, double dropout, double eps) : heads_(heads) {
  WINNAV_CHECK(hidden % heads == 0, "CrossAttention: hidden ", hidden, " is not a multiple of heads ", heads);
  query_ = register_module("query", torch::nn::Linear(hidden, hidden));
  key_ = register_module("key", torch::nn::Linear(hidden, hidden));
  value_ = register_module("value", torch::nn::Linear(hidden, hidden));
  out_ = register_module("out", torch::nn::Linear(hidden, hidden));
  norm_ = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({hidden}).eps(eps)));
  drop_ = register_module("drop", FastDropout(dropout));
}

HeadProjections HeadProjections::rows(const torch::Tensor& index, int64_t length) const {
  auto pick = [&](const torch::Tensor& t) {
    return t.defined() ? t.index_select(0, index).narrow(2, 0, std::min(length, t.size(2))) : t;
  };
  return {pick(query), pick(key), pick(value)};
}

HeadProjections CrossAttentionImpl::project(const torch::Tensor& x) {
  const int64_t b = x.size(0), l = x.size(1), d = x.size(2) / heads_;
  auto split = [&](const torch::Tensor& t) { return t.view({b, l, heads_, d}).transpose(1, 2); };
  return {split(query_(x)), split(key_(x)), split(value_(x))};
}

torch::Tensor CrossAttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& additive) {
  return forward(x, y, additive, {}, {});
}

torch::Tensor CrossAttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& additive,
                                          const HeadProjections& xProjected, const HeadProjections& yProjected) {
  const int64_t b = x.size(0), lq = x.size(1), lk = y.size(1), h = x.size(2), d = h / heads_;
  auto split = [&](const torch::Tensor& t, int64_t n) { return t.view({b, n, heads_, d}).transpose(1, 2); };
  const torch::Tensor q = xProjected.defined() ? xProjected.query : split(query_(x), lq);
  const torch::Tensor k = yProjected.defined() ? yProjected.key : split(key_(y), lk);
  const torch::Tensor v = yProjected.defined() ? yProjected.value : split(value_(y), lk);
  torch::Tensor scores = torch::matmul(q, k.transpose(-1, -2)) / std::sqrt(static_cast<double>(d));
  scores = scores + additive.unsqueeze(1);
  const torch::Tensor context =
      torch::matmul(drop_(torch::softmax(scores, -1)), v).transpose(1, 2).reshape({b, lq, h});
  return norm_(x + drop_(out_(context)));
}

CrossModalLayerImpl::CrossModalLayerImpl(int64_t hidden, int64_t heads, int64_t intermediate, double dropout,
                                         double eps) {
  cross_ = register_module("cross", CrossAttention(hidden, heads, dropout, eps));
  textSelf_ = register_module("text_self", EncoderLayer(hidden, heads, intermediate, dropout, eps));
  visualSelf_ = register_module("visual_self", EncoderLayer(hidden, heads, intermediate, dropout, eps));
}

std::pair<torch::Tensor, torch::Tensor> CrossModalLayerImpl::forward(const torch::Tensor& text,
                                                                     const torch::Tensor& textMask,
                                                                     const torch::Tensor& visual,
                                                                     const torch::Tensor& visualKeyMask,
                                                                     const torch::Tensor& visualSelfMask,
                                                                     bool updateText,
                                                                     const HeadProjections& textProjected,
                                                                     int64_t textQueries) {
  WINNAV_CHECK(visualSelfMask.dim() == 3 && visualSelfMask.size(1) == visual.size(1) &&
                   visualSelfMask.size(2) == visual.size(1),
               "CrossModalLayer: visualSelfMask must be [B, Lv, Lv]");
  WINNAV_CHECK(!textProjected.defined() || textProjected.key.size(2) == text.size(1),
               "CrossModalLayer: textProjected has ", textProjected.key.size(2), " tokens, the text ", text.size(1));
  // Both directions from the layer's inputs, through the one shared module.
  const torch::Tensor v = cross_->forward(visual, text, additiveKeyMask(textMask, visual.scalar_type()), {}, textProjected);
  if (!updateText) return {text, visualSelf_(v, visualSelfMask)};
  const torch::Tensor t = cross_->forward(text, visual, additiveKeyMask(visualKeyMask, text.scalar_type()), textProjected, {});
  return {textSelf_(t, textMask, textQueries), visualSelf_(v, visualSelfMask)};
}

torch::Tensor historyConnectivityMask(const torch::Tensor& visualKeyMask, const torch::Tensor& adjacency,
                                      int64_t historyBegin) {
  const int64_t b = visualKeyMask.size(0), lv = visualKeyMask.size(1), n = adjacency.size(1);
  WINNAV_CHECK(adjacency.dim() == 3 && adjacency.size(0) == b && adjacency.size(2) == n,
               "historyConnectivityMask: adjacency must be [B, n, n]");
  WINNAV_CHECK(historyBegin >= 0 && historyBegin + n <= lv, "historyConnectivityMask: history tokens [",
               historyBegin, ", ", historyBegin + n, ") do not fit in ", lv, " visual tokens");
  torch::Tensor allowed = visualKeyMask.unsqueeze(1).expand({b, lv, lv}).clone();
  torch::Tensor block = allowed.narrow(1, historyBegin, n).narrow(2, historyBegin, n);
  block.logical_and_(adjacency.to(torch::kBool));
  return torch::zeros({b, lv, lv}, torch::TensorOptions().device(visualKeyMask.device())).masked_fill(allowed.logical_not(), -1e4);
}

}  // namespace winnav::models
