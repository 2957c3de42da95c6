#include "winnav/models/TextEncoder.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <regex>
#include <sstream>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/models/StateDict.h"

namespace winnav::models {

std::string huggingFaceName(const std::string& ours) {
  static const std::vector<std::pair<std::regex, std::string>> rules = {
      {std::regex(R"(^words\.)"), "embeddings.word_embeddings."},
      {std::regex(R"(^positions\.)"), "embeddings.position_embeddings."},
      {std::regex(R"(^types\.)"), "embeddings.token_type_embeddings."},
      {std::regex(R"(^emb_norm\.)"), "embeddings.LayerNorm."},
      {std::regex(R"(^layer(\d+)\.(query|key|value)\.)"), "encoder.layer.$1.attention.self.$2."},
      {std::regex(R"(^layer(\d+)\.attn_out\.)"), "encoder.layer.$1.attention.output.dense."},
      {std::regex(R"(^layer(\d+)\.attn_norm\.)"), "encoder.layer.$1.attention.output.LayerNorm."},
      {std::regex(R"(^layer(\d+)\.inter\.)"), "encoder.layer.$1.intermediate.dense."},
      {std::regex(R"(^layer(\d+)\.out\.)"), "encoder.layer.$1.output.dense."},
      {std::regex(R"(^layer(\d+)\.out_norm\.)"), "encoder.layer.$1.output.LayerNorm."},
  };
  for (const auto& [pattern, replacement] : rules) {
    if (std::regex_search(ours, pattern)) return std::regex_replace(ours, pattern, replacement);
  }
  return ours;
}

std::string bertModelName(std::string name) {
  for (const char* prefix : {"module.", "bert."}) {
    if (name.rfind(prefix, 0) == 0) name = name.substr(std::strlen(prefix));
  }
  // The original bert-base-uncased checkpoint names LayerNorm's affine parameters as in TF.
  for (const auto& [old, now] : {std::pair<const char*, const char*>{"LayerNorm.gamma", "LayerNorm.weight"},
                                 {"LayerNorm.beta", "LayerNorm.bias"}}) {
    const std::string o(old);
    if (name.size() >= o.size() && name.compare(name.size() - o.size(), o.size(), o) == 0) {
      name = name.substr(0, name.size() - o.size()) + now;
    }
  }
  return name;
}

TextEncoderOptions TextEncoderOptions::small() {
  TextEncoderOptions o;
  o.hidden = 128;
  o.layers = 2;
  o.heads = 4;
  o.intermediate = 256;
  return o;
}

TextEncoderOptions TextEncoderOptions::medium() {
  TextEncoderOptions o = small();
  o.hidden = 256;
  o.intermediate = 512;
  return o;
}

void TextEncoderOptions::validate() const {
  validateFields(*this, "TextEncoderOptions");
  WINNAV_CHECK(hidden % heads == 0, "TextEncoderOptions: hidden must be a positive multiple of heads, got ", hidden,
               " and ", heads);
}

torch::Tensor additiveKeyMask(const torch::Tensor& keyMask, torch::ScalarType dtype) {
  return torch::zeros(keyMask.sizes(), torch::TensorOptions().dtype(dtype).device(keyMask.device()))
      .masked_fill(keyMask.logical_not(), -1e4)
      .unsqueeze(1);
}

EncoderLayerImpl::EncoderLayerImpl(int64_t hidden, int64_t heads, int64_t intermediate, double dropout, double eps)
    : heads_(heads) {
  query_ = register_module("query", torch::nn::Linear(hidden, hidden));
  key_ = register_module("key", torch::nn::Linear(hidden, hidden));
  value_ = register_module("value", torch::nn::Linear(hidden, hidden));
  attnOut_ = register_module("attn_out", torch::nn::Linear(hidden, hidden));
  attnNorm_ = register_module("attn_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({hidden}).eps(eps)));
  inter_ = register_module("inter", torch::nn::Linear(hidden, intermediate));
  out_ = register_module("out", torch::nn::Linear(intermediate, hidden));
  outNorm_ = register_module("out_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({hidden}).eps(eps)));
  drop_ = register_module("drop", FastDropout(dropout));
}

torch::Tensor EncoderLayerImpl::forward(const torch::Tensor& x, const torch::Tensor& mask, int64_t queries) {
  const int64_t b = x.size(0), l = x.size(1), h = x.size(2), d = h / heads_;
  const int64_t lq = queries < 0 ? l : std::min(queries, l);
  // Queries (and the residual stream) are the first lq tokens; keys and values all l.
  const torch::Tensor xq = lq == l ? x : x.narrow(1, 0, lq);
  auto split = [&](const torch::Tensor& t, int64_t n) { return t.view({b, n, heads_, d}).transpose(1, 2); };
  const torch::Tensor q = split(query_(xq), lq), k = split(key_(x), l), v = split(value_(x), l);
  torch::Tensor scores = torch::matmul(q, k.transpose(-1, -2)) / std::sqrt(static_cast<double>(d));
  torch::Tensor additive = mask.scalar_type() == torch::kBool ? additiveKeyMask(mask, scores.scalar_type()) : mask;
  if (additive.size(1) > 1 && additive.size(1) != lq) additive = additive.narrow(1, 0, lq);
  scores = scores + additive.unsqueeze(1);  // [B, 1, 1 or lq, L] over heads
  const torch::Tensor attn = drop_(torch::softmax(scores, -1));
  const torch::Tensor context = torch::matmul(attn, v).transpose(1, 2).reshape({b, lq, h});
  const torch::Tensor y = attnNorm_(xq + drop_(attnOut_(context)));
  return outNorm_(y + drop_(out_(torch::gelu(inter_(y)))));
}

TextEncoderImpl::TextEncoderImpl(const TextEncoderOptions& options) : options_(options) {
  options_.validate();
  words_ = register_module("words", torch::nn::Embedding(options_.vocabSize, options_.hidden));
  positions_ = register_module("positions", torch::nn::Embedding(options_.maxPositions, options_.hidden));
  types_ = register_module("types", torch::nn::Embedding(options_.typeVocab, options_.hidden));
  embNorm_ = register_module(
      "emb_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({options_.hidden}).eps(options_.layerNormEps)));
  drop_ = register_module("drop", FastDropout(options_.dropout));
  for (int64_t i = 0; i < options_.layers; ++i) {
    layers_.push_back(register_module("layer" + std::to_string(i),
                                      EncoderLayer(options_.hidden, options_.heads, options_.intermediate,
                                                   options_.dropout, options_.layerNormEps)));
  }
}

torch::Tensor TextEncoderImpl::forward(const torch::Tensor& ids, const torch::Tensor& mask) {
  WINNAV_CHECK(ids.dim() == 2 && ids.scalar_type() == torch::kInt64, "TextEncoder: ids must be [B, L] int64");
  WINNAV_CHECK(mask.sizes() == ids.sizes() && mask.scalar_type() == torch::kBool,
               "TextEncoder: mask must be [B, L] bool like ids");
  WINNAV_CHECK(ids.size(1) <= options_.maxPositions, "TextEncoder: ", ids.size(1), " tokens, at most ",
               options_.maxPositions);
  WINNAV_CHECK(ids.numel() == 0 || (ids.min().item<int64_t>() >= 0 && ids.max().item<int64_t>() < options_.vocabSize),
               "TextEncoder: token ids must lie in [0, ", options_.vocabSize, ")");
  const torch::Tensor pos = torch::arange(ids.size(1), ids.options()).unsqueeze(0);
  torch::Tensor x = words_(ids) + positions_(pos) + types_(torch::zeros_like(ids));
  x = drop_(embNorm_(x));
  for (auto& layer : layers_) x = layer->forward(x, mask);
  return x;
}

void TextEncoderImpl::saveNamedWeights(const std::filesystem::path& file) {
  torch::serialize::OutputArchive archive;
  for (const auto& p : named_parameters()) archive.write(huggingFaceName(p.key()), p.value().detach());
  // In memory first: LibTorch's file writer aborts the process when a write fails.
  std::ostringstream bytes;
  archive.save_to(bytes);
  writeFileAtomically(file, bytes.str());
}

void TextEncoderImpl::loadNamedWeights(const std::filesystem::path& file) {
  WINNAV_CHECK(std::filesystem::exists(file), file.string(), ": no such weights file");
  // A torch.save state dict (pytorch_model.bin, `winnav export`) or a TorchScript archive of
  // named tensors (saveNamedWeights), both under Hugging Face names.
  std::map<std::string, torch::Tensor> stateDict;
  torch::serialize::InputArchive archive;
  const bool isStateDict = isTorchSaveFile(file);
  if (isStateDict) {
    for (auto& [name, t] : readStateDict(file)) stateDict[bertModelName(name)] = t;
  } else {
    try {
      archive.load_from(file.string());
    } catch (const c10::Error& e) {
      throw Error(file.string() + ": neither a torch.save state dict nor a torch archive of named tensors: " +
                  e.what_without_backtrace());
    }
  }
  torch::NoGradGuard noGrad;
  for (auto& p : named_parameters()) {
    const std::string name = huggingFaceName(p.key());
    torch::Tensor t;
    if (isStateDict) {
      const auto it = stateDict.find(name);
      if (it != stateDict.end()) t = it->second;
    } else {
      archive.try_read(name, t);
    }
    WINNAV_CHECK(t.defined(), file.string(), ": has no tensor '", name, "'",
                 isStateDict ? " (nor under bert.; names are Hugging Face BertModel's)" : "");
    WINNAV_CHECK(t.sizes() == p.value().sizes(), file.string(), ": '", name, "' has shape ", t.sizes(),
                 ", the encoder expects ", p.value().sizes(), " (see the text encoder options: hidden, layers, ...)");
    WINNAV_CHECK(t.is_floating_point(), file.string(), ": '", name, "' is not a floating-point tensor");
    p.value().copy_(t);
  }
}

}  // namespace winnav::models
