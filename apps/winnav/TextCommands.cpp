// `winnav tokenize`: BERT WordPiece tokens and ids, one JSON object per instruction.
#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "Commands.h"
#include "winnav/core/Error.h"
#include "winnav/text/Tokenizer.h"

namespace winnav::cli {
namespace {

struct TokenizeOptions {
  std::string vocab, text;
  int32_t maxLength = 80;
};

/// {"tokens": [...], "ids": [...]} per instruction (--text - : one per stdin line).
void tokenize(const TokenizeOptions& o) {
  const std::filesystem::path vocab = o.vocab.empty() ? text::defaultVocabulary() : std::filesystem::path(o.vocab);
  WINNAV_CHECK(!vocab.empty(), "--vocab: no default vocabulary (../shared/data/bert-base-uncased/vocab.txt is absent)");
  const text::WordPieceTokenizer t = text::WordPieceTokenizer::load(vocab);
  auto emit = [&](const std::string& line) {
    const auto e = t.encode(line, o.maxLength);
    nlohmann::ordered_json j;
    j["tokens"] = e.tokens;
    j["ids"] = e.ids;
    std::cout << j.dump() << '\n';
  };
  if (o.text != "-") {
    emit(o.text);
    return;
  }
  size_t number = 0;
  for (std::string line; std::getline(std::cin, line);) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    try {
      emit(line);
    } catch (const Error& e) {
      throw Error("standard input: line " + std::to_string(number) + ": " + e.what());
    }
  }
}

}  // namespace

void registerTextCommands(CLI::App& app) {
  auto tok = std::make_shared<TokenizeOptions>();
  auto* tokCmd = app.add_subcommand("tokenize", "BERT WordPiece tokens and ids of an instruction");
  tokCmd->add_option("--vocab", tok->vocab, "vocabulary (default ../shared/data/bert-base-uncased/vocab.txt)");
  tokCmd->add_option("--text", tok->text, "the instruction; - reads one per line from standard input")->required();
  tokCmd->add_option("--max-length", tok->maxLength, "ids per instruction, [CLS] and [SEP] included")
      ->check(CLI::Range(2, 100000));
  tokCmd->callback([tok] { tokenize(*tok); });
}

}  // namespace winnav::cli
