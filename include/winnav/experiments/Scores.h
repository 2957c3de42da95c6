#pragma once
/// Scores that enter the results table without a training run of their own: the random walk,
/// and an earlier run's report.json read back.
#include <cstdint>
#include <filesystem>
#include <string>

#include "winnav/io/JsonReader.h"
#include "winnav/train/AgentTrainer.h"

namespace winnav::experiments {

/// The rule-based random agent (seeded by `seed`) on R2R `split` of `root`, scored with the
/// official metrics. Throws Error for a bad root or split.
train::AgentScores scoreRandom(const std::filesystem::path& root, const std::string& split, uint64_t seed);

/// One split's scores as train::AgentScores::toJson writes them into report.json (split,
/// episodes and the eight R2R metrics); throws Error naming `file` and the missing or bad field.
train::AgentScores scoresFromJson(const io::Json& j, const std::string& file);

}  // namespace winnav::experiments
