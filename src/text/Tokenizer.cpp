#include "winnav/text/Tokenizer.h"

#include <unicode/locid.h>
#include <unicode/normalizer2.h>
#include <unicode/uchar.h>
#include <unicode/unistr.h>
#include <unicode/utf8.h>

#include <fstream>

#include "winnav/core/BoundedRead.h"
#include "winnav/core/Error.h"
#include "winnav/core/Paths.h"

namespace winnav::text {
namespace {

constexpr size_t kMaxWordChars = 100;

bool isWhitespace(UChar32 c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || u_charType(c) == U_SPACE_SEPARATOR;
}

bool isControl(UChar32 c) {
  if (c == '\t' || c == '\n' || c == '\r') return false;
  switch (u_charType(c)) {
    case U_CONTROL_CHAR:
    case U_FORMAT_CHAR:
    case U_PRIVATE_USE_CHAR:
    case U_SURROGATE:
    case U_UNASSIGNED:
      return true;
    default:
      return false;
  }
}

bool isPunctuation(UChar32 c) {
  if ((c >= 33 && c <= 47) || (c >= 58 && c <= 64) || (c >= 91 && c <= 96) || (c >= 123 && c <= 126)) {
    return true;
  }
  switch (u_charType(c)) {
    case U_DASH_PUNCTUATION:
    case U_START_PUNCTUATION:
    case U_END_PUNCTUATION:
    case U_CONNECTOR_PUNCTUATION:
    case U_OTHER_PUNCTUATION:
    case U_INITIAL_PUNCTUATION:
    case U_FINAL_PUNCTUATION:
      return true;
    default:
      return false;
  }
}

// The CJK Unified Ideographs blocks BERT spaces out (not Hangul, Hiragana or Katakana).
bool isCjk(UChar32 c) {
  return (c >= 0x4E00 && c <= 0x9FFF) || (c >= 0x3400 && c <= 0x4DBF) || (c >= 0x20000 && c <= 0x2A6DF) ||
         (c >= 0x2A700 && c <= 0x2B73F) || (c >= 0x2B740 && c <= 0x2B81F) || (c >= 0x2B820 && c <= 0x2CEAF) ||
         (c >= 0xF900 && c <= 0xFAFF) || (c >= 0x2F800 && c <= 0x2FA1F);
}

std::vector<UChar32> decodeUtf8(const std::string& s) {
  std::vector<UChar32> out;
  const auto* p = reinterpret_cast<const uint8_t*>(s.data());
  const int32_t n = static_cast<int32_t>(s.size());
  int32_t i = 0;
  while (i < n) {
    const int32_t at = i;
    UChar32 c;
    U8_NEXT(p, i, n, c);
    WINNAV_CHECK(c >= 0, "text: invalid UTF-8 at byte ", at);
    out.push_back(c);
  }
  return out;
}

void appendUtf8(std::string& out, UChar32 c) {
  char buf[4];
  int32_t len = 0;
  UBool error = false;
  U8_APPEND(reinterpret_cast<uint8_t*>(buf), len, 4, c, error);
  if (!error) out.append(buf, static_cast<size_t>(len));
}

std::string utf8Of(const std::vector<UChar32>& cps, size_t begin, size_t end) {
  std::string out;
  for (size_t i = begin; i < end; ++i) appendUtf8(out, cps[i]);
  return out;
}

// Lower-case (full mapping) and strip accents (NFD, drop Mn) of one word.
std::vector<UChar32> lowerAndStrip(const std::vector<UChar32>& word) {
  icu::UnicodeString s;
  for (UChar32 c : word) s.append(c);
  s.toLower(icu::Locale::getRoot());
  UErrorCode status = U_ZERO_ERROR;
  const icu::Normalizer2* nfd = icu::Normalizer2::getNFDInstance(status);
  WINNAV_CHECK(U_SUCCESS(status), "text: ICU NFD normaliser unavailable: ", u_errorName(status));
  const icu::UnicodeString d = nfd->normalize(s, status);
  WINNAV_CHECK(U_SUCCESS(status), "text: NFD normalisation failed: ", u_errorName(status));
  std::vector<UChar32> out;
  for (int32_t i = 0; i < d.length();) {
    const UChar32 c = d.char32At(i);
    i += U16_LENGTH(c);
    if (u_charType(c) != U_NON_SPACING_MARK) out.push_back(c);
  }
  return out;
}

}  // namespace

std::vector<std::string> basicTokenize(const std::string& text) {
  // Clean and space out CJK; then whitespace words.
  std::vector<std::vector<UChar32>> words(1);
  auto breakWord = [&] {
    if (!words.back().empty()) words.emplace_back();
  };
  for (UChar32 c : decodeUtf8(text)) {
    if (c == 0 || c == 0xFFFD || isControl(c)) continue;
    if (isWhitespace(c)) {
      breakWord();
    } else if (isCjk(c)) {
      breakWord();
      words.back().push_back(c);
      breakWord();
    } else {
      words.back().push_back(c);
    }
  }
  std::vector<std::string> out;
  for (const auto& w : words) {
    if (w.empty()) continue;
    const std::vector<UChar32> norm = lowerAndStrip(w);
    std::vector<UChar32> piece;
    auto flush = [&] {
      if (!piece.empty()) out.push_back(utf8Of(piece, 0, piece.size()));
      piece.clear();
    };
    for (UChar32 c : norm) {
      if (isPunctuation(c)) {
        flush();
        out.push_back(utf8Of({c}, 0, 1));
      } else if (isWhitespace(c)) {  // NFD or lower-casing never makes spaces, but be safe
        flush();
      } else {
        piece.push_back(c);
      }
    }
    flush();
  }
  return out;
}

WordPieceTokenizer WordPieceTokenizer::fromTokens(std::vector<std::string> tokens, const std::string& source) {
  WordPieceTokenizer t;
  for (size_t i = 0; i < tokens.size(); ++i) {
    WINNAV_CHECK(!tokens[i].empty(), source, ": line ", i + 1, ": empty token");
    const bool fresh = t.ids_.emplace(tokens[i], static_cast<int32_t>(i)).second;
    WINNAV_CHECK(fresh, source, ": line ", i + 1, ": duplicate token '", tokens[i], "'");
  }
  t.tokens_ = std::move(tokens);
  auto special = [&](const char* name) {
    const auto it = t.ids_.find(name);
    WINNAV_CHECK(it != t.ids_.end(), source, ": the vocabulary has no ", name, " token");
    return it->second;
  };
  t.unk_ = special("[UNK]");
  t.cls_ = special("[CLS]");
  t.sep_ = special("[SEP]");
  t.pad_ = special("[PAD]");
  return t;
}

WordPieceTokenizer WordPieceTokenizer::load(const std::filesystem::path& vocabFile) {
  std::ifstream in(vocabFile, std::ios::binary);
  WINNAV_CHECK(in.good(), vocabFile.string(), ": cannot open the vocabulary");
  std::vector<std::string> tokens;
  for (std::string line; getLineBounded(in, line, vocabFile.string(), tokens.size() + 1);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    tokens.push_back(line);
  }
  WINNAV_CHECK(!tokens.empty(), vocabFile.string(), ": empty vocabulary");
  return fromTokens(std::move(tokens), vocabFile.string());
}

int32_t WordPieceTokenizer::id(const std::string& token) const {
  const auto it = ids_.find(token);
  return it == ids_.end() ? unk_ : it->second;
}

std::vector<std::string> WordPieceTokenizer::tokenize(const std::string& text) const {
  std::vector<std::string> out;
  for (const std::string& word : basicTokenize(text)) {
    const std::vector<UChar32> cps = decodeUtf8(word);
    if (cps.size() > kMaxWordChars) {
      out.push_back(tokens_[static_cast<size_t>(unk_)]);
      continue;
    }
    std::vector<std::string> pieces;
    size_t start = 0;
    bool bad = false;
    while (start < cps.size()) {
      size_t end = cps.size();
      std::string found;
      while (start < end) {
        std::string sub = (start > 0 ? "##" : "") + utf8Of(cps, start, end);
        if (ids_.count(sub) > 0) {
          found = std::move(sub);
          break;
        }
        --end;
      }
      if (found.empty()) {
        bad = true;
        break;
      }
      pieces.push_back(std::move(found));
      start = end;
    }
    if (bad) {
      out.push_back(tokens_[static_cast<size_t>(unk_)]);
    } else {
      out.insert(out.end(), pieces.begin(), pieces.end());
    }
  }
  return out;
}

WordPieceTokenizer::Encoding WordPieceTokenizer::encode(const std::string& text, int32_t maxLength) const {
  WINNAV_CHECK(maxLength >= 2, "tokenizer: maxLength must be >= 2 ([CLS] and [SEP]), got ", maxLength);
  Encoding e;
  e.tokens = tokenize(text);
  if (e.tokens.size() > static_cast<size_t>(maxLength - 2)) e.tokens.resize(static_cast<size_t>(maxLength - 2));
  e.ids.reserve(e.tokens.size() + 2);
  e.ids.push_back(cls_);
  for (const std::string& t : e.tokens) e.ids.push_back(id(t));
  e.ids.push_back(sep_);
  return e;
}

std::filesystem::path defaultVocabulary() {
  const auto dir = sharedDataDir();
  if (!dir) return {};
  return *dir / "bert-base-uncased" / "vocab.txt";
}

}  // namespace winnav::text
