// BERT WordPiece tokenization: the basic tokenizer's cleaning, lower-casing, accent stripping,
// punctuation and CJK splitting; greedy longest-match WordPiece on a small vocabulary; and a
// table of hand-checked splits and ids with the real bert-base-uncased vocabulary.
#include <gtest/gtest.h>

#include "TestUtil.h"
#include "winnav/core/Error.h"
#include "winnav/text/Tokenizer.h"

namespace winnav::text {
namespace {

using Tokens = std::vector<std::string>;

TEST(Tokenizer, BasicTokenizationCleansLowersStripsAndSplits) {
  EXPECT_EQ(basicTokenize("the bathroom's walk-in closet"),
            (Tokens{"the", "bathroom", "'", "s", "walk", "-", "in", "closet"}));
  EXPECT_EQ(basicTokenize("na\xc3\xafve"), (Tokens{"naive"}));                        // naïve
  EXPECT_EQ(basicTokenize("CAF\xc3\x89 \xc3\x9c" "ber"), (Tokens{"cafe", "uber"}));      // CAFÉ Über
  EXPECT_EQ(basicTokenize("Stop.Then, go!"), (Tokens{"stop", ".", "then", ",", "go", "!"}));
  EXPECT_EQ(basicTokenize("  tab\there\nnew\r\n"), (Tokens{"tab", "here", "new"}));
  EXPECT_EQ(basicTokenize("a\xc2\xa0" "b"), (Tokens{"a", "b"}));                      // no-break space
  EXPECT_EQ(basicTokenize("x\x01y\x7f"), (Tokens{"xy"}));                             // controls dropped
  EXPECT_EQ(basicTokenize("go\xe5\x8c\x97\xe4\xba\xacnow"),                           // go北京now
            (Tokens{"go", "\xe5\x8c\x97", "\xe4\xba\xac", "now"}));
  EXPECT_EQ(basicTokenize("\xe2\x80\x9c" "door\xe2\x80\x9d"), (Tokens{"\xe2\x80\x9c", "door", "\xe2\x80\x9d"}));  // “door”
  EXPECT_EQ(basicTokenize("$5 + 3^2"), (Tokens{"$", "5", "+", "3", "^", "2"}));
  EXPECT_TRUE(basicTokenize("   ").empty());
  EXPECT_NE(test::errorMessage([] { basicTokenize("ok \xff bad"); }).find("byte 3"), std::string::npos);
}

WordPieceTokenizer toyVocabulary() {
  return WordPieceTokenizer::fromTokens(
      {"[PAD]", "[UNK]", "[CLS]", "[SEP]", "un", "##aff", "##able", "aff", "walk", "##ing", "##s", "in", "the", "."},
      "toy");
}

TEST(Tokenizer, WordPieceTakesTheLongestPiecesFromTheLeft) {
  const WordPieceTokenizer t = toyVocabulary();
  EXPECT_EQ(t.tokenize("Unaffable walking"), (Tokens{"un", "##aff", "##able", "walk", "##ing"}));
  EXPECT_EQ(t.tokenize("walks in the walk."), (Tokens{"walk", "##s", "in", "the", "walk", "."}));
  // A word with an unmatched remainder is one [UNK], not a partial split.
  EXPECT_EQ(t.tokenize("walkx the"), (Tokens{"[UNK]", "the"}));
  EXPECT_EQ(t.tokenize(std::string(101, 'a')), (Tokens{"[UNK]"}));
  const auto e = t.encode("walking in the walk", 5);
  EXPECT_EQ(e.tokens, (Tokens{"walk", "##ing", "in"}));
  EXPECT_EQ(e.ids, (std::vector<int32_t>{2, 8, 9, 11, 3}));
  EXPECT_EQ(t.encode("").ids, (std::vector<int32_t>{2, 3}));
  EXPECT_EQ(t.id("nope"), t.unkId());
  EXPECT_THROW(t.encode("x", 1), Error);
}

TEST(Tokenizer, BadVocabulariesAreRefused) {
  EXPECT_NE(test::errorMessage([] { WordPieceTokenizer::fromTokens({"[PAD]", "[UNK]", "[CLS]", "[SEP]", "a", "a"}, "v.txt"); })
                .find("line 6: duplicate token 'a'"),
            std::string::npos);
  EXPECT_NE(test::errorMessage([] { WordPieceTokenizer::fromTokens({"[PAD]", "[CLS]", "[SEP]"}, "v.txt"); }).find("[UNK]"),
            std::string::npos);
  EXPECT_NE(test::errorMessage([] { WordPieceTokenizer::load("/nonexistent/vocab.txt"); }).find("/nonexistent/vocab.txt"),
            std::string::npos);
}

// Splits checked by hand against ../shared/data/bert-base-uncased/vocab.txt (ids are 0-based
// line numbers there).
TEST(TokenizerRealData, BertBaseUncasedSplitsAndIds) {
  const auto vocab = defaultVocabulary();
  if (vocab.empty()) GTEST_SKIP() << "no shared data (../shared/data/bert-base-uncased)";
  const WordPieceTokenizer t = WordPieceTokenizer::load(vocab);
  EXPECT_EQ(t.size(), 30522u);
  EXPECT_EQ(t.padId(), 0);
  EXPECT_EQ(t.unkId(), 100);
  EXPECT_EQ(t.clsId(), 101);
  EXPECT_EQ(t.sepId(), 102);
  const std::vector<std::pair<std::string, Tokens>> table = {
      {"the bathroom's walk-in closet", {"the", "bathroom", "'", "s", "walk", "-", "in", "closet"}},
      {"na\xc3\xafve", {"naive"}},
      {"unaffable", {"una", "##ffa", "##ble"}},
      {"Walk past the TV, then stop at the 2nd door.",
       {"walk", "past", "the", "tv", ",", "then", "stop", "at", "the", "2nd", "door", "."}},
      {"Go into the kitchenette and the mudroom", {"go", "into", "the", "kitchen", "##ette", "and", "the", "mud", "##room"}},
      {"room 101", {"room", "101"}},
      {"\xe5\x8c\x97\xe4\xba\xac", {"\xe5\x8c\x97", "\xe4\xba\xac"}},  // 北京
      {"hi \xf0\x9f\x98\x80", {"hi", "[UNK]"}},                     // an emoji is not in the vocabulary
  };
  for (const auto& [text, want] : table) EXPECT_EQ(t.tokenize(text), want) << text;
  const auto e = t.encode("the bathroom's walk-in closet.");
  EXPECT_EQ(e.ids, (std::vector<int32_t>{101, 1996, 5723, 1005, 1055, 3328, 1011, 1999, 9346, 1012, 102}));
  // Truncation to the default 80 ids keeps [CLS] and [SEP].
  std::string longText;
  for (int i = 0; i < 100; ++i) longText += "walk ";
  const auto l = t.encode(longText);
  EXPECT_EQ(l.ids.size(), 80u);
  EXPECT_EQ(l.tokens.size(), 78u);
  EXPECT_EQ(l.ids.front(), 101);
  EXPECT_EQ(l.ids.back(), 102);
}

}  // namespace
}  // namespace winnav::text
