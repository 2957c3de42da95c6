#pragma once
/// BERT WordPiece tokenization (bert-base-uncased), reproducing the reference tokenizer:
///  1. basic tokenization: drop NUL, U+FFFD and control characters, map whitespace to spaces,
///     put spaces around CJK ideographs, split on whitespace, lower-case (full Unicode
///     mapping), strip accents (NFD, then drop non-spacing marks), split off every punctuation
///     character (ASCII symbols and Unicode P* categories) as its own token;
///  2. WordPiece: each word is split greedily into the longest vocabulary entries from the
///     left, continuations prefixed "##"; a word with no such split, or longer than 100
///     characters, becomes [UNK].
/// Unicode properties come from ICU.
#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

#include "winnav/core/FastHash.h"

namespace winnav::text {

/// Step 1 alone: the basic tokens of `text` (UTF-8). Throws Error naming the byte offset of
/// invalid UTF-8.
std::vector<std::string> basicTokenize(const std::string& text);

class WordPieceTokenizer {
 public:
  /// One token per line, id = line index (0-based). Throws Error naming the file and line for
  /// a missing file, an empty or duplicate token, or a vocabulary without [UNK], [CLS], [SEP]
  /// and [PAD].
  static WordPieceTokenizer load(const std::filesystem::path& vocabFile);
  /// From tokens in id order (same checks; `source` names them in messages).
  static WordPieceTokenizer fromTokens(std::vector<std::string> tokens, const std::string& source);

  /// WordPiece tokens of `text`, no special tokens.
  std::vector<std::string> tokenize(const std::string& text) const;

  struct Encoding {
    std::vector<std::string> tokens;  ///< without [CLS]/[SEP], truncated like ids
    std::vector<int32_t> ids;         ///< [CLS] tokens... [SEP], at most maxLength ids
  };
  /// Tokens and ids of `text`, truncated so that ids hold at most maxLength (>= 2) entries.
  Encoding encode(const std::string& text, int32_t maxLength = 80) const;

  /// Id of `token`, or the [UNK] id.
  int32_t id(const std::string& token) const;
  const std::string& token(int32_t id) const { return tokens_.at(static_cast<size_t>(id)); }
  size_t size() const { return tokens_.size(); }
  int32_t unkId() const { return unk_; }
  int32_t clsId() const { return cls_; }
  int32_t sepId() const { return sep_; }
  int32_t padId() const { return pad_; }

 private:
  std::vector<std::string> tokens_;
  std::unordered_map<std::string, int32_t, FastStringHash> ids_;
  int32_t unk_ = -1, cls_ = -1, sep_ = -1, pad_ = -1;
};

/// ../shared/data/bert-base-uncased/vocab.txt where the shared data is, else empty.
std::filesystem::path defaultVocabulary();

}  // namespace winnav::text
