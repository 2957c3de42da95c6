#pragma once
// Tests of the trainers: a small generated world with semantic features and a WordPiece
// vocabulary of its own words, so that the tests need no shared data.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "winnav/features/FeatureStore.h"
#include "winnav/features/SemanticSensor.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/text/Tokenizer.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::test {

/// Writes to `vocab` the special tokens and every word of the instructions of `root`'s train
/// and validation splits (R2R; with `reverie`, REVERIE's too and the BBox object names).
inline void writeWorldVocabulary(const std::filesystem::path& root, const std::filesystem::path& vocab,
                                 bool reverie = false) {
  std::set<std::string> words;
  auto add = [&](std::string text) {
    std::replace(text.begin(), text.end(), '#', ' ');
    for (const std::string& w : text::basicTokenize(text)) words.insert(w);
  };
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  for (const io::Task task : {io::Task::kR2R, io::Task::kReverie}) {
    if (task == io::Task::kReverie && !reverie) continue;
    for (const char* split : {"train", "val_seen", "val_unseen"}) {
      for (const io::EpisodeRecord& r : io::loadEpisodes(task, paths.episodes(task, split))) {
        for (const std::string& instr : r.instructions) add(instr);
      }
    }
  }
  if (reverie) {
    for (const io::ViewpointObjects& v : io::loadBBoxDir(paths.bboxDir(), {})) {
      for (const io::BBoxObject& o : v.objects) add(o.name);
    }
  }
  std::ofstream out(vocab);
  out << "[PAD]\n[UNK]\n[CLS]\n[SEP]\n";
  for (const std::string& w : words) out << w << "\n";
}

/// The world of `config` in `root`, its semantic features (default noise) in `features` and
/// writeWorldVocabulary's vocabulary in `vocab`.
inline void makeTrainTestWorld(const std::filesystem::path& root, const world::WorldConfig& config,
                               const std::filesystem::path& features, const std::filesystem::path& vocab,
                               bool reverie = false) {
  world::generateWorld(root, config);
  features::writeHdf5(*features::buildSemanticFeatures(root, features::SemanticConfig{}), features);
  writeWorldVocabulary(root, vocab, reverie);
}

}  // namespace winnav::test
