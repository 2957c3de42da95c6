#pragma once
/// Inverted dropout whose mask comes from a counter-based generator (SplitMix64) seeded by one
/// draw from LibTorch's default CPU generator per call. The maths is torch::nn::Dropout's: each
/// element is kept with probability 1 − p and then scaled by 1 / (1 − p), the gradient is the
/// same mask, and eval mode is the identity; the draws differ. On CPU the native op fills its
/// mask with a serial bernoulli_, which cost about a third of the cross-modal layers' forward
/// time in `winnav bench train`; this one draws two elements per 64-bit step. CUDA tensors use
/// the native op. Tensors only.
#include <torch/torch.h>

namespace winnav::models {

/// `x` with dropout `p` in [0, 1) when `training`, else `x` itself.
torch::Tensor fastDropout(const torch::Tensor& x, double p, bool training);

class FastDropoutImpl : public torch::nn::Module {
 public:
  explicit FastDropoutImpl(double p);
  torch::Tensor forward(const torch::Tensor& x) { return fastDropout(x, p_, is_training()); }
  double p() const { return p_; }

 private:
  double p_;
};
TORCH_MODULE(FastDropout);

}  // namespace winnav::models
