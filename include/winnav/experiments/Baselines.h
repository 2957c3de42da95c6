#pragma once
/// `winnav baselines`: every rule-based agent (shortest, random, stop) on one task's split,
/// scored with the official metrics, as the README's baseline tables show them.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "winnav/eval/TaskData.h"
#include "winnav/experiments/Table.h"

namespace winnav::experiments {

/// The rule agents' scores on one task.
struct BaselinesTable {
  /// "R2R val_unseen: N instructions in M scans (rates in %, lengths in m)"
  std::string caption;
  /// "agent", then the task's summary metrics (eval::EvalReport::summary order), 2 decimals.
  Table table;
  /// Per agent, in table order: its name and summary, for JSON output.
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, double>>>> summaries;
};

/// Runs and scores the three rule agents on `data` (the random agent seeded by `seed`).
BaselinesTable runBaselines(const eval::TaskData& data, uint64_t seed);

}  // namespace winnav::experiments
