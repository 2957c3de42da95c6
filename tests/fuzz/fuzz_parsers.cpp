// One libFuzzer harness per parser, chosen at compile time by WINNAV_FUZZ_TARGET (see
// tests/fuzz/CMakeLists.txt): connectivity, r2r, reverie, bbox, objpos, roomlabels,
// submission, tsv, hdf5, tokenizer, json.
#include <string>
#include <vector>

#include "FuzzInput.h"
#include "winnav/eval/Submission.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/JsonReader.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/text/Tokenizer.h"

namespace {

using namespace winnav;

#define WINNAV_FUZZ_IS(name) (std::string(WINNAV_FUZZ_TARGET) == name)

void fuzzOne(const uint8_t* data, size_t size) {
  if (WINNAV_FUZZ_IS("connectivity")) {
    const auto f = fuzz::writeInput(data, size, "fz_connectivity.json");
    fuzz::expectCleanError([&] { io::loadConnectivity(f); });
  } else if (WINNAV_FUZZ_IS("r2r")) {
    const auto f = fuzz::writeInput(data, size, "R2R_val_seen.json");
    fuzz::expectCleanError([&] { io::loadR2R(f); });
  } else if (WINNAV_FUZZ_IS("reverie")) {
    const auto f = fuzz::writeInput(data, size, "REVERIE_val_seen.json");
    fuzz::expectCleanError([&] { io::loadReverie(f); });
  } else if (WINNAV_FUZZ_IS("bbox")) {
    const auto f = fuzz::writeInput(data, size, "fz_0123456789abcdef0123456789abcdef.json");
    fuzz::expectCleanError([&] { io::loadBBoxFile(f); });
  } else if (WINNAV_FUZZ_IS("objpos")) {
    const auto f = fuzz::writeInput(data, size, "objpos.json");
    fuzz::expectCleanError([&] { io::loadObjectPositions(f); });
  } else if (WINNAV_FUZZ_IS("roomlabels")) {
    const auto f = fuzz::writeInput(data, size, "vp2room_label.json");
    fuzz::expectCleanError([&] { io::loadRoomLabels(f); });
  } else if (WINNAV_FUZZ_IS("submission")) {
    const auto f = fuzz::writeInput(data, size, "preds.json");
    fuzz::expectCleanError([&] { eval::readSubmission(f); });
  } else if (WINNAV_FUZZ_IS("tsv")) {
    const auto f = fuzz::writeInput(data, size, "features.tsv");
    fuzz::expectCleanError([&] { features::loadTsv(f); });
  } else if (WINNAV_FUZZ_IS("hdf5")) {
    const auto f = fuzz::writeInput(data, size, "features.hdf5");
    fuzz::expectCleanError([&] { features::loadHdf5(f); });
  } else if (WINNAV_FUZZ_IS("tokenizer")) {
    // The first line is text to tokenize, the rest a vocabulary.
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    const size_t cut = bytes.find('\n');
    const std::string text = bytes.substr(0, cut);
    std::vector<std::string> vocab{"[PAD]", "[UNK]", "[CLS]", "[SEP]"};
    if (cut != std::string::npos) {
      size_t from = cut + 1;
      while (from <= bytes.size()) {
        const size_t end = std::min(bytes.find('\n', from), bytes.size());
        vocab.push_back(bytes.substr(from, end - from));
        from = end + 1;
      }
    }
    fuzz::expectCleanError([&] {
      const text::WordPieceTokenizer t = text::WordPieceTokenizer::fromTokens(vocab, "fuzz vocabulary");
      t.encode(text, 80);
    });
  } else if (WINNAV_FUZZ_IS("json")) {
    fuzz::expectCleanError([&] { io::parseJson(std::string(reinterpret_cast<const char*>(data), size), "fuzz"); });
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzzOne(data, size);
  return 0;
}
