// TextEncoder on synthetic ids: shapes, padding cannot change real tokens' outputs, the
// Hugging Face parameter names round-trip through named weights, and bad input is refused.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <unistd.h>

#include <filesystem>

#include "winnav/core/Error.h"
#include "winnav/models/TextEncoder.h"

namespace winnav::models {
namespace {

TextEncoderOptions tiny() {
  TextEncoderOptions o = TextEncoderOptions::small();
  o.vocabSize = 50;
  o.hidden = 16;
  o.heads = 2;
  o.intermediate = 32;
  o.maxPositions = 12;
  o.dropout = 0;
  return o;
}

TEST(TextEncoder, ShapesAndPaddingInvariance) {
  torch::manual_seed(1);
  TextEncoder enc(tiny());
  enc->eval();
  torch::Tensor ids = torch::tensor({{2, 7, 9, 3, 0, 0}, {2, 5, 3, 0, 0, 0}}, torch::kInt64);
  const torch::Tensor mask = ids.ne(0) | torch::tensor({{1, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0}}).to(torch::kBool);
  const torch::Tensor out = enc->forward(ids, mask);
  EXPECT_EQ(out.sizes(), (std::vector<int64_t>{2, 6, 16}));
  // Whatever sits in the padding, the real tokens' outputs do not change.
  torch::Tensor other = ids.clone();
  other.index_put_({0, 5}, 41);
  other.index_put_({1, 4}, 17);
  const torch::Tensor again = enc->forward(other, mask);
  EXPECT_TRUE(torch::allclose(out[0].slice(0, 0, 4), again[0].slice(0, 0, 4), 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(out[1].slice(0, 0, 3), again[1].slice(0, 0, 3), 1e-5, 1e-6));
  // But a real token does.
  other.index_put_({0, 1}, 8);
  EXPECT_FALSE(torch::allclose(out[0][0], enc->forward(other, mask)[0][0]));
}

TEST(TextEncoder, NamedWeightsRoundTripWithBertNames) {
  torch::manual_seed(2);
  TextEncoder a(tiny()), b(tiny());
  a->eval();
  b->eval();
  const auto file = std::filesystem::temp_directory_path() /
                    ("winnav_text_encoder_" + std::to_string(::getpid()) + ".pt");
  a->saveNamedWeights(file);
  torch::serialize::InputArchive archive;
  archive.load_from(file.string());
  torch::Tensor t;
  EXPECT_TRUE(archive.try_read("embeddings.word_embeddings.weight", t));
  EXPECT_TRUE(archive.try_read("encoder.layer.1.attention.self.query.weight", t));
  EXPECT_TRUE(archive.try_read("encoder.layer.0.output.LayerNorm.bias", t));
  const torch::Tensor ids = torch::tensor({{2, 4, 6, 3}}, torch::kInt64);
  const torch::Tensor mask = torch::ones({1, 4}, torch::kBool);
  EXPECT_FALSE(torch::allclose(a->forward(ids, mask), b->forward(ids, mask)));
  b->loadNamedWeights(file);
  EXPECT_TRUE(torch::allclose(a->forward(ids, mask), b->forward(ids, mask)));
  // A file of another shape is refused, naming the tensor.
  TextEncoderOptions wider = tiny();
  wider.hidden = 32;
  wider.intermediate = 64;
  TextEncoder c(wider);
  EXPECT_THROW(c->loadNamedWeights(file), Error);
  EXPECT_THROW(c->loadNamedWeights(file.string() + ".missing"), Error);
  std::filesystem::remove(file);
}

TEST(TextEncoder, RefusesBadInputAndOptions) {
  TextEncoder enc(tiny());
  const torch::Tensor mask = torch::ones({1, 3}, torch::kBool);
  EXPECT_THROW(enc->forward(torch::tensor({{1, 2, 50}}, torch::kInt64), mask), Error);
  EXPECT_THROW(enc->forward(torch::zeros({1, 13}, torch::kInt64), torch::ones({1, 13}, torch::kBool)), Error);
  EXPECT_THROW(enc->forward(torch::zeros({1, 3}, torch::kInt64), torch::ones({1, 4}, torch::kBool)), Error);
  TextEncoderOptions bad = tiny();
  bad.heads = 3;
  EXPECT_THROW(TextEncoder{bad}, Error);
  // The paper profile has the paper's size.
  const TextEncoderOptions p = TextEncoderOptions::paper();
  EXPECT_EQ(p.hidden, 768);
  EXPECT_EQ(p.heads, 12);
  EXPECT_EQ(p.layers, 9);
}

}  // namespace
}  // namespace winnav::models
