// ViewCnn on synthetic tensors: shapes, analytic vs finite-difference gradients, save/load.
#include <gtest/gtest.h>
#include <torch/serialize.h>
#include <torch/torch.h>

#include <filesystem>

#include "winnav/models/ViewCnn.h"

namespace winnav::models {
namespace {

TEST(ViewCnn, OutputShapes) {
  torch::manual_seed(1);
  ViewCnn net(ViewCnnOptions{});
  const torch::Tensor x = torch::rand({3, 4, 60, 80});
  const ViewCnnOutput out = net->forward(x);
  EXPECT_EQ(out.features.sizes(), (std::vector<int64_t>{3, 128}));
  EXPECT_EQ(out.roomLogits.sizes(), (std::vector<int64_t>{3, 30}));
  EXPECT_EQ(out.objectLogits.sizes(), (std::vector<int64_t>{3, 42}));
  EXPECT_TRUE(out.features.ge(0).all().item<bool>());
  EXPECT_EQ(net->encode(x).sizes(), out.features.sizes());
  // Tiny images: pooling stops once a side is below 2.
  EXPECT_EQ(net->forward(torch::rand({2, 4, 3, 5})).roomLogits.sizes(),
            (std::vector<int64_t>{2, 30}));
}

TEST(ViewCnn, RejectsBadInputAndOptions) {
  ViewCnn net(ViewCnnOptions{});
  EXPECT_THROW(net->forward(torch::rand({2, 3, 30, 40})), c10::Error);
  EXPECT_THROW(net->forward(torch::rand({4, 30, 40})), c10::Error);
  EXPECT_THROW(ViewCnn(ViewCnnOptions{}.numBlocks(0)), c10::Error);
  EXPECT_THROW(ViewCnn(ViewCnnOptions{}.width(0)), c10::Error);
}

// Central finite differences of a scalar of all three outputs against autograd, in double
// precision, for every input element and the first conv's weights.
TEST(ViewCnn, GradientMatchesFiniteDifferences) {
  torch::manual_seed(7);
  ViewCnn net(ViewCnnOptions{}
                  .inChannels(2)
                  .width(3)
                  .numBlocks(2)
                  .featureDim(5)
                  .numRoomTypes(3)
                  .numObjectClasses(4));
  net->to(torch::kDouble);
  net->eval();  // batch norm uses its running statistics: a fixed function of the input
  const torch::Tensor x0 = torch::rand({2, 2, 8, 8}, torch::kDouble);
  const torch::Tensor wf = torch::randn({2, 5}, torch::kDouble);
  const torch::Tensor wr = torch::randn({2, 3}, torch::kDouble);
  const torch::Tensor wo = torch::randn({2, 4}, torch::kDouble);
  auto scalar = [&](const torch::Tensor& x) {
    const ViewCnnOutput out = net->forward(x);
    return (out.features * wf).sum() + (out.roomLogits * wr).sum() +
           (out.objectLogits * wo).sum();
  };
  torch::Tensor x = x0.clone().requires_grad_(true);
  scalar(x).backward();
  const torch::Tensor gradX = x.grad().clone();
  torch::Tensor weight = net->named_parameters()["convs.0.weight"];
  const torch::Tensor gradW = weight.grad().clone();

  torch::NoGradGuard noGrad;
  const double eps = 1e-6;
  auto check = [&](torch::Tensor& param, const torch::Tensor& analytic, const torch::Tensor& input) {
    torch::Tensor flat = param.view({-1});
    const torch::Tensor a = analytic.reshape({-1});
    int64_t bad = 0;
    for (int64_t i = 0; i < flat.numel(); ++i) {
      const double saved = flat[i].item<double>();
      flat[i] = saved + eps;
      const double up = scalar(input).item<double>();
      flat[i] = saved - eps;
      const double down = scalar(input).item<double>();
      flat[i] = saved;
      const double numeric = (up - down) / (2 * eps);
      const double exact = a[i].item<double>();
      if (std::abs(numeric - exact) > 1e-5 + 1e-4 * std::abs(exact)) ++bad;
    }
    return bad;
  };
  torch::Tensor xin = x0.clone();
  EXPECT_EQ(check(xin, gradX, xin), 0);
  EXPECT_EQ(check(weight, gradW, x0), 0);
  EXPECT_GT(gradX.abs().sum().item<double>(), 0);
}

TEST(ViewCnn, SaveLoadRoundTripGivesIdenticalOutputs) {
  torch::manual_seed(3);
  const ViewCnnOptions options = ViewCnnOptions{}.width(8).featureDim(16);
  ViewCnn a(options);
  // A training step so batch-norm running statistics differ from their initial values.
  a->train();
  a->forward(torch::rand({4, 4, 30, 40}));
  a->eval();
  const auto file = std::filesystem::temp_directory_path() / "winnav_test_view_cnn.pt";
  torch::save(a, file.string());
  torch::manual_seed(99);
  ViewCnn b(options);
  torch::load(b, file.string());
  b->eval();
  const torch::Tensor x = torch::rand({3, 4, 30, 40});
  const ViewCnnOutput oa = a->forward(x), ob = b->forward(x);
  EXPECT_TRUE(torch::equal(oa.features, ob.features));
  EXPECT_TRUE(torch::equal(oa.roomLogits, ob.roomLogits));
  EXPECT_TRUE(torch::equal(oa.objectLogits, ob.objectLogits));
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace winnav::models
