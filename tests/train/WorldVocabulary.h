#pragma once
// Tests of the trainers: a WordPiece vocabulary of a generated world's own words, so that the
// tests need no shared data.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/text/Tokenizer.h"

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

}  // namespace winnav::test
