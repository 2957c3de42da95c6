#include "winnav/models/FastDropout.h"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <mutex>

#include "winnav/core/Error.h"

namespace winnav::models {
namespace {

uint64_t splitMix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// One 64-bit draw from the default CPU generator: what torch::manual_seed makes repeatable.
uint64_t drawSeed() {
  auto* gen = at::check_generator<at::CPUGeneratorImpl>(at::detail::getDefaultCPUGenerator());
  const std::lock_guard<std::mutex> lock(gen->mutex_);
  return gen->random64();
}

}  // namespace

torch::Tensor fastDropout(const torch::Tensor& x, double p, bool training) {
  WINNAV_CHECK(std::isfinite(p) && p >= 0 && p < 1, "dropout: p must be in [0, 1), got ", p);
  if (!training || p == 0) return x;
  if (!x.device().is_cpu()) return torch::dropout(x, p, true);
  torch::Tensor mask = torch::empty(x.sizes(), x.options().dtype(torch::kFloat32).requires_grad(false));
  float* m = mask.data_ptr<float>();
  const int64_t n = mask.numel();
  const uint32_t threshold = static_cast<uint32_t>(std::min(4294967295.0, std::ldexp(p, 32)));
  const float scale = static_cast<float>(1.0 / (1.0 - p));
  uint64_t state = drawSeed();
  int64_t i = 0;
  for (; i + 1 < n; i += 2) {
    const uint64_t z = splitMix64(state);
    m[i] = static_cast<uint32_t>(z) >= threshold ? scale : 0.0f;
    m[i + 1] = static_cast<uint32_t>(z >> 32) >= threshold ? scale : 0.0f;
  }
  if (i < n) m[i] = static_cast<uint32_t>(splitMix64(state)) >= threshold ? scale : 0.0f;
  return x * mask.to(x.scalar_type());
}

FastDropoutImpl::FastDropoutImpl(double p) : p_(p) {
  WINNAV_CHECK(std::isfinite(p) && p >= 0 && p < 1, "dropout: p must be in [0, 1), got ", p);
}

}  // namespace winnav::models
