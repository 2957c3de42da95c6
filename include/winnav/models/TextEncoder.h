#pragma once
/// The instruction encoder: a BERT-style transformer (word + position + segment embeddings,
/// post-LayerNorm encoder layers with GELU feed-forward blocks). Parameter names follow the
/// Hugging Face BERT layout (embeddings.word_embeddings, encoder.layer.N.attention.self.query,
/// ...), so converted pre-trained weights load by name (loadNamedWeights); without them the
/// encoder trains from scratch. Tensors only.
#include <cstdint>
#include <filesystem>
#include <torch/torch.h>

#include "winnav/core/Fields.h"
#include "winnav/models/FastDropout.h"

namespace winnav::models {

struct TextEncoderOptions {
  int64_t vocabSize = 30522;
  int64_t hidden = 768;
  int64_t layers = 9;        ///< HAMT/TD-STP text layers
  int64_t heads = 12;
  int64_t intermediate = 3072;
  int64_t maxPositions = 512;
  int64_t typeVocab = 2;
  double dropout = 0.1;
  double layerNormEps = 1e-12;
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("vocabSize", "word pieces").atLeast(1), c.vocabSize);
    visit(Field("hidden", "hidden size (a multiple of heads)").atLeast(1), c.hidden);
    visit(Field("layers", "transformer layers").atLeast(0), c.layers);
    visit(Field("heads", "attention heads").atLeast(1), c.heads);
    visit(Field("intermediate", "feed-forward size").atLeast(1), c.intermediate);
    visit(Field("maxPositions", "longest instruction, tokens").atLeast(2), c.maxPositions);
    visit(Field("typeVocab", "token types").atLeast(1), c.typeVocab);
    visit(Field("dropout", "dropout").inOpen(0, 1), c.dropout);
    visit(Field("layerNormEps", "layer norm epsilon").above(0), c.layerNormEps);
  }
  /// 768-d, 12 heads, 9 layers (the paper's text stream).
  static TextEncoderOptions paper() { return {}; }
  /// Trains on 2 CPU cores in minutes: 128-d, 4 heads, 2 layers.
  static TextEncoderOptions small();
  /// small at twice the width: 256-d, 4 heads, 2 layers, feed-forward 512.
  static TextEncoderOptions medium();
  /// Throws winnav::Error naming the field.
  void validate() const;
};

/// One post-LN transformer layer with a key padding mask; shared by later cross-modal layers.
class EncoderLayerImpl : public torch::nn::Module {
 public:
  EncoderLayerImpl(int64_t hidden, int64_t heads, int64_t intermediate, double dropout, double eps);
  /// x [B, L, H]; keyMask [B, L] bool (true = attend) or an additive [B, 1 or L, L] float mask
  /// (0 = attend, large negative = blocked). Returns [B, L, H]. With queries >= 0, only the
  /// first `queries` tokens are computed ([B, queries, H]; they still attend to all L): the
  /// same rows as the full call.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask, int64_t queries = -1);

 private:
  int64_t heads_;
  torch::nn::Linear query_{nullptr}, key_{nullptr}, value_{nullptr}, attnOut_{nullptr};
  torch::nn::LayerNorm attnNorm_{nullptr}, outNorm_{nullptr};
  torch::nn::Linear inter_{nullptr}, out_{nullptr};
  FastDropout drop_{nullptr};
};
TORCH_MODULE(EncoderLayer);

/// Additive attention mask [B, 1, L] from a key padding mask [B, L] (true = attend).
torch::Tensor additiveKeyMask(const torch::Tensor& keyMask, torch::ScalarType dtype);

/// Our parameter name ("layer0.query.weight") -> Hugging Face BertModel's
/// ("encoder.layer.0.attention.self.query.weight").
std::string huggingFaceName(const std::string& ours);
/// A name of a BERT checkpoint as BertModel's: without a "module." (DataParallel) or "bert."
/// (BertFor* models) prefix, LayerNorm.gamma/beta (the original TF-converted checkpoint) as
/// LayerNorm.weight/bias.
std::string bertModelName(std::string name);

class TextEncoderImpl : public torch::nn::Module {
 public:
  explicit TextEncoderImpl(const TextEncoderOptions& options);
  /// ids [B, L] int64, mask [B, L] bool (true = real token). Returns [B, L, hidden]; position
  /// 0 ([CLS]) summarises the instruction.
  torch::Tensor forward(const torch::Tensor& ids, const torch::Tensor& mask);
  /// Copies every tensor of `file` into the parameter of the same Hugging Face name
  /// (huggingFaceName). `file` is a torch.save state dict (Hugging Face's pytorch_model.bin of
  /// bert-base-uncased, a BertModel's state_dict(), `winnav export`'s file; names as
  /// bertModelName reads them) or a TorchScript archive of named tensors (saveNamedWeights).
  /// Throws Error naming the file and the first missing, misshapen or non-float name; names of
  /// the file without a parameter are ignored (the pooler, the pre-training heads).
  void loadNamedWeights(const std::filesystem::path& file);
  /// Writes the parameters as a torch archive of named tensors (the loadNamedWeights format).
  void saveNamedWeights(const std::filesystem::path& file);
  /// The word-piece table's rows for `ids` (any shape): [..., hidden].
  torch::Tensor embedWords(const torch::Tensor& ids) { return words_(ids); }
  const TextEncoderOptions& options() const { return options_; }

 private:
  TextEncoderOptions options_;
  torch::nn::Embedding words_{nullptr}, positions_{nullptr}, types_{nullptr};
  torch::nn::LayerNorm embNorm_{nullptr};
  FastDropout drop_{nullptr};
  std::vector<EncoderLayer> layers_;
};
TORCH_MODULE(TextEncoder);

}  // namespace winnav::models
