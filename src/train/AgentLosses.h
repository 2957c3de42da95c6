#pragma once
// Internal to winnav_train: the navigation agents' losses (TD-STP's recipe, anchors 2.5) as
// functions of a rollout's records, so that each can be tested on its own.
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "MapClasses.h"

namespace winnav::train::detail {

/// Cross-entropy of `logits` [B, A] to `target` [B] (rows with kIgnore skipped), summed and
/// divided by B.
torch::Tensor summedCrossEntropy(const torch::Tensor& logits, const torch::Tensor& target);

/// The history teacher's target during a sampled rollout (TD-STP): among the allowed actions
/// `options` (logit slot, node the action leads to), the one whose node lies furthest along
/// `referencePath`; when none is on it, the one with the smallest `distanceToGoal`. The
/// earlier option wins ties, so put stop first. Throws Error when `options` is empty.
int64_t historyTeacherTarget(const std::vector<std::pair<int64_t, int32_t>>& options,
                             const std::vector<int32_t>& referencePath,
                             const std::function<double(int32_t)>& distanceToGoal);

/// What A2C keeps of each decision of a sampled rollout.
struct SampledDecisions {
  std::vector<torch::Tensor> logProbs, values, entropies;  ///< [B] each
  std::vector<std::vector<float>> rewards, active;         ///< [B] each; active: 1 where the item decided
};

/// A2C: discounted returns with `gamma`, bootstrapped from the critic for items that did not
/// stop (maxActions cut them); policy loss −log π · advantage, critic loss 0.5·(R − V)², minus
/// entropyWeight × entropy, all divided by the number of decisions (at least 1).
torch::Tensor a2cLoss(const SampledDecisions& d, const std::vector<uint8_t>& stopped, double gamma,
                      double entropyWeight, const torch::TensorOptions& options);

}  // namespace winnav::train::detail
