// `winnav tokenize`: BERT WordPiece tokens and ids, one JSON object per instruction.
#include <iostream>
#include <nlohmann/json.hpp>

#include "Commands.h"
#include "winnav/core/Error.h"
#include "winnav/text/Tokenizer.h"

namespace winnav::cli {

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

}  // namespace winnav::cli
