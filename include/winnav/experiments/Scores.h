#pragma once
/// Scores that enter the results table without a training run of their own: the random walk,
/// and an earlier run's report.json read back.
#include <cstdint>
#include <filesystem>
#include <string>

#include "winnav/io/JsonReader.h"
#include "winnav/train/AgentTrainer.h"

namespace winnav::experiments {

/// The rule-based random agent (seeded by `seed`) on `split` of `task` of `root`, scored with
/// the official metrics (REVERIE: it picks a random visible object). Throws Error for a bad
/// root or split.
train::AgentScores scoreRandom(const std::filesystem::path& root, const std::string& split, uint64_t seed,
                               io::Task task = io::Task::kR2R);

/// One split's scores as train::AgentScores::toJson writes them into report.json (split,
/// episodes, the task when not R2R, and the task's metrics: the eight of R2R, or REVERIE's six
/// and the biggest-box reference's two where present); throws Error naming `file` and the
/// missing or bad field.
train::AgentScores scoresFromJson(const io::Json& j, const std::string& file);

}  // namespace winnav::experiments
