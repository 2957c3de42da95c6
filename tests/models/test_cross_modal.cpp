// The cross-modal layer: shapes, and TD-STP's connectivity mask: a history token's output does
// not depend on a history token it is not adjacent to, but does on an adjacent one.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "winnav/core/Error.h"
#include "winnav/models/CrossModal.h"

namespace winnav::models {
namespace {

TEST(CrossModal, ConnectivityMaskBlocksNonAdjacentHistoryNodes) {
  torch::manual_seed(4);
  CrossModalLayer layer(16, 2, 32, 0.0);
  layer->eval();
  const torch::Tensor text = torch::randn({1, 5, 16});
  const torch::Tensor textMask = torch::ones({1, 5}, torch::kBool);
  // Visual tokens: [history CLS, h0, h1, h2, obs]; history h0-h1-h2 is a chain.
  torch::Tensor visual = torch::randn({1, 5, 16});
  const torch::Tensor keyMask = torch::ones({1, 5}, torch::kBool);
  const torch::Tensor adjacency = torch::tensor({{{1, 1, 0}, {1, 1, 1}, {0, 1, 1}}}).to(torch::kBool);
  const torch::Tensor mask = historyConnectivityMask(keyMask, adjacency, 1);
  ASSERT_EQ(mask.sizes(), (std::vector<int64_t>{1, 5, 5}));
  EXPECT_LT(mask[0][1][3].item<float>(), -1000.0f);  // h0 -> h2 blocked
  EXPECT_EQ(mask[0][1][2].item<float>(), 0.0f);      // h0 -> h1 open
  EXPECT_EQ(mask[0][0][3].item<float>(), 0.0f);      // the CLS sees every history token
  EXPECT_EQ(mask[0][4][1].item<float>(), 0.0f);      // so does the observation
  auto run = [&](const torch::Tensor& v) { return layer->forward(text, textMask, v, keyMask, mask).second; };
  const torch::Tensor base = run(visual);
  EXPECT_EQ(base.sizes(), (std::vector<int64_t>{1, 5, 16}));
  // Changing h2 leaves h0's output unchanged (not adjacent) but changes h1's (adjacent).
  torch::Tensor changed = visual.clone();
  changed[0][3] += torch::randn({16});
  const torch::Tensor after = run(changed);
  EXPECT_TRUE(torch::allclose(base[0][1], after[0][1], 1e-5, 1e-6));
  EXPECT_FALSE(torch::allclose(base[0][2], after[0][2], 1e-4, 1e-5));
  // Without the mask the change would reach h0.
  const torch::Tensor open = torch::zeros({1, 5, 5});
  EXPECT_FALSE(torch::allclose(layer->forward(text, textMask, visual, keyMask, open).second[0][1],
                               layer->forward(text, textMask, changed, keyMask, open).second[0][1], 1e-4, 1e-5));
  EXPECT_THROW(historyConnectivityMask(keyMask, adjacency, 3), Error);
}

}  // namespace
}  // namespace winnav::models

namespace winnav::models {
namespace {

// Dropout's maths with a cheaper mask: keep with probability 1 − p, scale by 1 / (1 − p), the
// same mask in the gradient, repeatable under torch::manual_seed, the identity in eval mode.
TEST(FastDropout, KeepsOneMinusPScaledAndRepeatsUnderTheSeed) {
  const torch::Tensor x = torch::ones({1000, 1001}, torch::requires_grad());
  torch::manual_seed(3);
  const torch::Tensor y = fastDropout(x, 0.3, true);
  const double kept = y.ne(0).to(torch::kFloat64).mean().item<double>();
  EXPECT_NEAR(kept, 0.7, 0.003);  // 1e6 draws: 5 standard deviations
  EXPECT_TRUE(torch::allclose(y.masked_select(y.ne(0)), torch::full({1}, 1 / 0.7)));
  EXPECT_NEAR(y.mean().item<double>(), 1.0, 0.005);
  y.sum().backward();
  EXPECT_TRUE(torch::equal(x.grad(), y.detach()));
  torch::manual_seed(3);
  EXPECT_TRUE(torch::equal(fastDropout(x, 0.3, true), y));
  EXPECT_FALSE(torch::equal(fastDropout(x, 0.3, true), y));  // the next call draws a new mask
  // Neighbouring elements are independent (two per 64-bit draw).
  const torch::Tensor keep = y.detach().ne(0).to(torch::kFloat64).reshape(-1);
  const double both = (keep.narrow(0, 0, keep.numel() - 1) * keep.narrow(0, 1, keep.numel() - 1)).mean().item<double>();
  EXPECT_NEAR(both, 0.49, 0.004);
  EXPECT_TRUE(torch::equal(fastDropout(x, 0.3, false), x));
  EXPECT_TRUE(torch::equal(fastDropout(x, 0.0, true), x));
  EXPECT_THROW(fastDropout(x, 1.0, true), Error);
  FastDropout module(0.5);
  module->eval();
  EXPECT_TRUE(torch::equal(module(x), x));
}

}  // namespace
}  // namespace winnav::models
