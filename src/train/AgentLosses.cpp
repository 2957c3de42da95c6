#include "AgentLosses.h"

#include <algorithm>
#include <limits>

#include "winnav/core/Error.h"

namespace winnav::train::detail {

torch::Tensor summedCrossEntropy(const torch::Tensor& logits, const torch::Tensor& target) {
  namespace F = torch::nn::functional;
  return F::cross_entropy(logits, target, F::CrossEntropyFuncOptions().ignore_index(kIgnore).reduction(torch::kSum)) /
         logits.size(0);
}

int64_t historyTeacherTarget(const std::vector<std::pair<int64_t, int32_t>>& options,
                             const std::vector<int32_t>& referencePath,
                             const std::function<double(int32_t)>& distanceToGoal) {
  WINNAV_CHECK(!options.empty(), "historyTeacherTarget: no allowed action");
  const auto pathIndex = [&](int32_t node) {
    for (size_t i = referencePath.size(); i-- > 0;) {
      if (referencePath[i] == node) return static_cast<int64_t>(i);
    }
    return int64_t{-1};
  };
  int64_t best = options.front().first, bestIndex = -1;
  for (const auto& [slot, node] : options) {
    const int64_t i = pathIndex(node);
    if (i > bestIndex) {
      bestIndex = i;
      best = slot;
    }
  }
  if (bestIndex >= 0) return best;
  double bestD = std::numeric_limits<double>::infinity();
  for (const auto& [slot, node] : options) {
    const double d = distanceToGoal(node);
    if (d < bestD - 1e-6) {
      bestD = d;
      best = slot;
    }
  }
  return best;
}

torch::Tensor a2cLoss(const SampledDecisions& d, const std::vector<uint8_t>& stopped, double gamma,
                      double entropyWeight, const torch::TensorOptions& options) {
  const size_t steps = d.rewards.size();
  const int64_t b = static_cast<int64_t>(stopped.size());
  std::vector<float> ret(static_cast<size_t>(b), 0.0f);
  std::vector<uint8_t> seen(static_cast<size_t>(b), 0);
  torch::Tensor policy = torch::zeros({}, options), critic = policy.clone(), entropy = policy.clone();
  double total = 0;
  for (size_t k = steps; k-- > 0;) {
    torch::Tensor rt = torch::zeros({b});
    torch::Tensor mk = torch::zeros({b});
    const torch::Tensor v = d.values[k].detach().to(torch::kCPU);
    for (int64_t i = 0; i < b; ++i) {
      if (d.active[k][i] == 0) continue;
      if (!seen[i]) {
        seen[i] = 1;
        // The item's last decision: bootstrap from the critic when maxActions cut it.
        if (!stopped[i]) ret[i] = v[i].item<float>();
      }
      ret[i] = static_cast<float>(d.rewards[k][i] + gamma * ret[i]);
      rt[i] = ret[i];
      mk[i] = 1.0f;
      total += 1;
    }
    const torch::Tensor r = rt.to(options.device()), m = mk.to(options.device());
    const torch::Tensor adv = (r - d.values[k].detach()) * m;
    policy = policy - (d.logProbs[k] * adv).sum();
    critic = critic + 0.5 * ((r - d.values[k]).pow(2) * m).sum();
    entropy = entropy + (d.entropies[k] * m).sum();
  }
  const double norm = std::max(1.0, total);
  return (policy + critic - entropyWeight * entropy) / norm;
}

}  // namespace winnav::train::detail
