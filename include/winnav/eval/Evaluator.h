#pragma once
/// Scores a whole submission against a split with the official formulas.
#include <string>
#include <utility>
#include <vector>

#include "winnav/eval/Metrics.h"
#include "winnav/eval/Submission.h"
#include "winnav/sim/ObjectIndex.h"

namespace winnav::eval {

struct EpisodeResult {
  std::string instrId;
  R2RScores r2r;          ///< filled for R2R
  ReverieScores reverie;  ///< filled for REVERIE
};

/// Per-episode results and their means.
struct EvalReport {
  io::Task task = io::Task::kR2R;
  std::vector<EpisodeResult> episodes;  ///< in split order
  /// Means in reporting units: rates ×100, lengths in metres. Keys (in this order): R2R
  /// tl, ne, sr, osr, spl, ndtw, sdtw, cls; REVERIE sr, osr, spl, rgs, rgspl, tl.
  std::vector<std::pair<std::string, double>> summary() const;
  /// One episode's values under the same keys (fractions ×100 as well).
  static std::vector<std::pair<std::string, double>> values(io::Task task,
                                                            const EpisodeResult& result);
};

/// Validates the predictions (Error naming the first bad entry, prefixed by `label`) and
/// scores every instruction of the split. REVERIE needs `objects`; a split without reference
/// paths (test) cannot be scored and throws.
EvalReport evaluate(const sim::EpisodeSet& split, const graph::GraphSet& graphs,
                    const std::vector<Prediction>& predictions, const sim::ObjectIndex* objects,
                    const std::string& label);

}  // namespace winnav::eval
