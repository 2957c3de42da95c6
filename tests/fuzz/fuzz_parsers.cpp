// One libFuzzer harness per parser, chosen at compile time by WINNAV_FUZZ_TARGET (see
// tests/fuzz/CMakeLists.txt): connectivity, r2r, reverie, bbox, objpos, roomlabels,
// submission, tsv, hdf5, tokenizer, json.
#include <hdf5.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <functional>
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

// A parser that reads a file: the name it expects, and the call.
struct FileParser {
  const char* target;
  const char* fileName;
  std::function<void(const std::filesystem::path&)> load;
};

const std::vector<FileParser>& fileParsers() {
  static const std::vector<FileParser> parsers = {
      {"connectivity", "fz_connectivity.json", [](const auto& f) { io::loadConnectivity(f); }},
      {"r2r", "R2R_val_seen.json", [](const auto& f) { io::loadR2R(f); }},
      {"reverie", "REVERIE_val_seen.json", [](const auto& f) { io::loadReverie(f); }},
      {"bbox", "fz_0123456789abcdef0123456789abcdef.json", [](const auto& f) { io::loadBBoxFile(f); }},
      {"objpos", "objpos.json", [](const auto& f) { io::loadObjectPositions(f); }},
      {"roomlabels", "vp2room_label.json", [](const auto& f) { io::loadRoomLabels(f); }},
      {"submission", "preds.json", [](const auto& f) { eval::readSubmission(f); }},
      {"tsv", "features.tsv", [](const auto& f) { features::loadTsv(f); }},
      {"hdf5", "features.hdf5", [](const auto& f) { features::loadHdf5(f); }},
  };
  return parsers;
}

// The tokenizer: the first line is text to tokenize, the rest a vocabulary.
void fuzzTokenizer(const std::string& bytes) {
  const size_t cut = bytes.find('\n');
  std::vector<std::string> vocab{"[PAD]", "[UNK]", "[CLS]", "[SEP]"};
  if (cut != std::string::npos) {
    for (size_t from = cut + 1; from <= bytes.size();) {
      const size_t end = std::min(bytes.find('\n', from), bytes.size());
      vocab.push_back(bytes.substr(from, end - from));
      from = end + 1;
    }
  }
  fuzz::expectCleanError([&] {
    text::WordPieceTokenizer::fromTokens(vocab, "fuzz vocabulary").encode(bytes.substr(0, cut), 80);
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const FileParser* parser = [] {
    const auto& all = fileParsers();
    const auto it = std::find_if(all.begin(), all.end(),
                                 [](const FileParser& p) { return std::strcmp(p.target, WINNAV_FUZZ_TARGET) == 0; });
    // libhdf5 callocs its metadata cache (over 1 MiB) at every open and frees it at close; with
    // its free lists unbounded the block is reused, where under ASan each one came fresh from
    // mmap and was faulted in page by page (a third of the harness's time).
    if (std::strcmp(WINNAV_FUZZ_TARGET, "hdf5") == 0) H5set_free_list_limits(-1, -1, -1, -1, -1, -1);
    return it == all.end() ? nullptr : &*it;
  }();
  if (parser != nullptr) {
    const auto f = fuzz::writeInput(data, size, parser->fileName);
    fuzz::expectCleanError([&] { parser->load(f); });
    return 0;
  }
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  if (std::strcmp(WINNAV_FUZZ_TARGET, "tokenizer") == 0) {
    fuzzTokenizer(bytes);
  } else if (std::strcmp(WINNAV_FUZZ_TARGET, "json") == 0) {
    fuzz::expectCleanError([&] { io::parseJson(bytes, "fuzz"); });
  } else {
    std::abort();  // a target CMakeLists.txt names but this file does not know
  }
  return 0;
}
