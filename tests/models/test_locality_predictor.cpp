// LocalityPredictor on synthetic tensors: the egocentric mapper's geometry (a view straight
// ahead fills the cells ahead up to its depth; turning the agent rotates the map), shapes of a
// step, the loss's masking, and autograd against finite differences on a tiny module.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "winnav/core/Error.h"
#include "winnav/models/LocalityPredictor.h"

namespace winnav::models {
namespace {

LocalityPredictorOptions smallOptions(int64_t grid, int64_t dim) {
  LocalityPredictorOptions o;
  o.grid = grid;
  o.featureDim = dim;
  o.mapChannels = 4;
  o.decoderDim = 8;
  o.hiddenDim = 8;
  o.actionDim = 3;
  o.dropout = 0;
  return o;
}

// Only view `view` sees anything, at `depth` metres.
torch::Tensor oneDepth(int64_t view, float depth) {
  torch::Tensor d = torch::zeros({1, 12});
  d[0][view] = depth;
  return d;
}

TEST(LocalityPredictor, AViewStraightAheadFillsTheCellsAheadUpToItsDepth) {
  torch::manual_seed(3);
  LocalityPredictor net(smallOptions(9, 6));
  const int64_t g = 9, centre = 4;
  // The agent faces heading 0 (+y); view 0 faces it too. Depth 1.6 m: the cells 0.5, 1.0 and
  // 1.5 m ahead are seen, the one 2.0 m ahead is not.
  const torch::Tensor cover = net->coverage(oneDepth(0, 1.6f), torch::zeros({1}));
  ASSERT_EQ(cover.sizes(), (std::vector<int64_t>{1, 12, g * g}));
  const torch::Tensor seen = cover[0][0].view({g, g});
  EXPECT_TRUE(seen[centre][centre].item<bool>());
  for (int64_t k = 1; k <= 3; ++k) EXPECT_TRUE(seen[centre - k][centre].item<bool>()) << k;
  EXPECT_FALSE(seen[centre - 4][centre].item<bool>());
  // Nothing behind or beside the agent, nothing from the views without depth.
  for (int64_t r = centre + 1; r < g; ++r) EXPECT_FALSE(seen[r].any().item<bool>()) << r;
  EXPECT_FALSE(seen[centre][0].item<bool>());
  EXPECT_FALSE(seen[centre][g - 1].item<bool>());
  EXPECT_FALSE(cover[0].slice(0, 1, 12).any().item<bool>());
  // Every seen cell lies within the view's 30° half-sector and within the depth.
  for (int64_t r = 0; r < g; ++r) {
    for (int64_t c = 0; c < g; ++c) {
      if (!seen[r][c].item<bool>() || (r == centre && c == centre)) continue;
      const double ahead = 0.5 * static_cast<double>(centre - r), right = 0.5 * static_cast<double>(c - centre);
      EXPECT_LE(std::hypot(ahead, right), 1.6);
      EXPECT_LE(std::abs(std::atan2(right, ahead)), M_PI / 6 + 1e-6);
    }
  }
  // The map holds the view's projected feature there and zeros elsewhere; the last channel is
  // the visibility.
  const torch::Tensor f = torch::rand({1, 12, 6});
  auto [map, visible] = net->project(f, oneDepth(0, 1.6f), torch::zeros({1}));
  ASSERT_EQ(map.sizes(), (std::vector<int64_t>{1, g * g, 5}));
  EXPECT_TRUE(torch::equal(visible[0], cover[0][0]));
  const int64_t ahead1 = (centre - 1) * g + centre;
  EXPECT_EQ(map[0][ahead1][4].item<float>(), 1.0f);
  EXPECT_EQ(map[0][0][4].item<float>(), 0.0f);
  EXPECT_TRUE(map[0][0].abs().sum().item<float>() == 0.0f);
  // A view facing right (view 3, heading 90°) for an agent facing 90° is "ahead" too.
  const torch::Tensor turned = net->coverage(oneDepth(3, 1.6f), torch::full({1}, static_cast<float>(M_PI / 2)));
  EXPECT_TRUE(torch::equal(turned[0][3], cover[0][0]));
}

TEST(LocalityPredictor, TurningTheAgentRotatesTheMap) {
  torch::manual_seed(5);
  LocalityPredictor net(smallOptions(7, 5));
  const torch::Tensor f = torch::rand({2, 12, 5});
  const torch::Tensor d = torch::rand({2, 12}) * 3.0 + 0.2;
  auto [m0, v0] = net->project(f, d, torch::tensor({0.0f, 0.5f}));
  // The same panoramas seen by agents turned 90° to the right.
  auto [m1, v1] = net->project(f, d, torch::tensor({static_cast<float>(M_PI / 2), static_cast<float>(0.5 + M_PI / 2)}));
  const int64_t g = 7;
  // Turning right: what was to the right is now ahead, i.e. the grid turns counter-clockwise.
  const torch::Tensor a = m0.view({2, g, g, -1});
  const torch::Tensor b = m1.view({2, g, g, -1});
  const torch::Tensor expected = torch::rot90(a, 1, {1, 2});
  EXPECT_TRUE(torch::allclose(b, expected)) << (b - expected).abs().max().item<float>();
  EXPECT_TRUE(torch::equal(v1.view({2, g, g}), torch::rot90(v0.view({2, g, g}), 1, {1, 2})));
  // And a 90° turn is not the identity: the maps differ.
  EXPECT_FALSE(torch::allclose(a, b));
}

TEST(LocalityPredictor, StepShapesAndState) {
  torch::manual_seed(2);
  LocalityPredictorOptions o = smallOptions(5, 7);
  LocalityPredictor net(o);
  LocalityState s = net->initialState(3);
  const torch::Tensor f = torch::rand({3, 12, 7});
  const torch::Tensor d = torch::rand({3, 12}) * 2;
  const torch::Tensor h = torch::rand({3}) * 6;
  const torch::Tensor a = torch::tensor({{0.f, 0.f, 1.f}, {1.f, 0.f, 0.f}, {0.f, 1.f, 0.f}});
  const LocalityStep out = net->step(f, d, h, a, s);
  EXPECT_EQ(out.logits.sizes(), (std::vector<int64_t>{3, 25, 31}));
  EXPECT_EQ(out.probeLogits.sizes(), (std::vector<int64_t>{3, 25, 31}));
  EXPECT_EQ(out.visible.sizes(), (std::vector<int64_t>{3, 25}));
  EXPECT_EQ(s.h.sizes(), (std::vector<int64_t>{3, 8}));
  EXPECT_TRUE(torch::equal(s.prevMap, out.map));
  // The recurrent state matters: the same input after one step predicts differently.
  const LocalityStep again = net->step(f, d, h, a, s);
  EXPECT_FALSE(torch::allclose(again.logits, out.logits));
  // Bad shapes and options are refused with a message.
  LocalityState wrong = net->initialState(2);
  EXPECT_THROW(net->step(f, d, h, a, wrong), Error);
  EXPECT_THROW(net->step(torch::rand({3, 12, 6}), d, h, a, s), Error);
  EXPECT_THROW(net->coverage(torch::rand({3, 11}), h), Error);
  LocalityPredictorOptions even = o;
  even.grid = 4;
  EXPECT_THROW(LocalityPredictor{even}, Error);
}

TEST(LocalityPredictor, LossSumsOverCellsAndIgnoresUnknownCellsAndPadding) {
  const torch::Tensor logits = torch::zeros({2, 3, 4});  // uniform: log 4 per cell
  torch::Tensor target = torch::tensor({{0, 1, -100}, {2, 2, 2}}, torch::kInt64);
  const double l4 = std::log(4.0);
  EXPECT_NEAR(localityLoss(logits, target, torch::tensor({true, false})).item<double>(), 2 * l4, 1e-5);
  EXPECT_NEAR(localityLoss(logits, target, torch::tensor({true, true})).item<double>(), (2 + 3) * l4 / 2, 1e-5);
}

// Central finite differences of the loss of two steps against autograd, in double precision,
// for a sample of every parameter tensor (the probe's loss is left out: it is detached).
TEST(LocalityPredictor, GradientMatchesFiniteDifferences) {
  torch::manual_seed(11);
  LocalityPredictor net(smallOptions(3, 4));
  net->to(torch::kFloat64);
  const auto dbl = torch::TensorOptions().dtype(torch::kFloat64);
  const torch::Tensor f = torch::rand({2, 12, 4}, dbl);
  const torch::Tensor d = torch::rand({2, 12}, dbl) * 2 + 0.3;
  const torch::Tensor h = torch::tensor({0.3, 2.0}, dbl);
  const torch::Tensor a = torch::tensor({{0.0, 0.0, 1.0}, {0.5, 0.5, 0.0}}, dbl);
  const torch::Tensor target = torch::tensor({{0, 30, 2, -100, 1, 1, 3, 3, 0}, {5, 5, 5, 5, 30, 30, 30, 1, 2}},
                                             torch::kInt64);
  const torch::Tensor rows = torch::tensor({true, true});
  auto loss = [&] {
    LocalityState s = net->initialState(2, dbl);
    torch::Tensor total = torch::zeros({}, dbl);
    for (int step = 0; step < 2; ++step) {
      const LocalityStep out = net->step(f, d, h, a, s);
      total = total + localityLoss(out.logits, target, rows);
    }
    return total;
  };
  net->zero_grad();
  loss().backward();
  int checked = 0;
  for (auto& p : net->named_parameters()) {
    if (!p.value().grad().defined()) {  // only the probe is outside the predictor's loss
      EXPECT_EQ(p.key().rfind("probe", 0), 0u) << p.key();
      continue;
    }
    torch::Tensor flat = p.value().data().view({-1});
    const torch::Tensor grad = p.value().grad().view({-1});
    for (int64_t i = 0; i < flat.numel(); i += std::max<int64_t>(1, flat.numel() / 5)) {
      const double old = flat[i].item<double>();
      const double eps = 1e-6;
      torch::NoGradGuard guard;
      flat[i] = old + eps;
      const double up = loss().item<double>();
      flat[i] = old - eps;
      const double down = loss().item<double>();
      flat[i] = old;
      const double numeric = (up - down) / (2 * eps);
      EXPECT_NEAR(grad[i].item<double>(), numeric, 1e-5 * std::max(1.0, std::abs(numeric))) << p.key() << "[" << i << "]";
      ++checked;
    }
  }
  EXPECT_GT(checked, 30);
  // The visible-only probe reads a detached map: its loss trains the probe and nothing else.
  net->zero_grad();
  LocalityState s = net->initialState(2, dbl);
  localityLoss(net->step(f, d, h, a, s).probeLogits, target, rows).backward();
  for (auto& p : net->named_parameters()) {
    const torch::Tensor g = p.value().grad();
    const bool nonzero = g.defined() && g.abs().sum().item<double>() > 0;
    EXPECT_EQ(nonzero, p.key().rfind("probe", 0) == 0) << p.key();
  }
}

}  // namespace
}  // namespace winnav::models
