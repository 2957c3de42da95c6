#pragma once
/// Rule-based reference agents, run through the batched environment:
///  - shortest: follows the shortest path to the goal and stops there (REVERIE: predicts the
///    goal object) — an upper bound that must score SR = SPL = 100;
///  - random: a seeded random walk of 0–8 moves (uniform count, uniform candidate each move);
///  - stop: stops at once.
#include <cstdint>
#include <string>
#include <vector>

#include "winnav/eval/Submission.h"
#include "winnav/eval/TaskData.h"

namespace winnav::agents {

enum class RuleAgent { kShortest, kRandom, kStop };

/// "shortest" / "random" / "stop"; throws Error otherwise.
RuleAgent parseRuleAgent(const std::string& name);
const char* ruleAgentName(RuleAgent agent);

/// Runs `agent` on every instruction of the split; returns one prediction per instruction in
/// split order. Episode i's randomness comes from Rng::forItem(seed, i), so results do not
/// depend on batch size. REVERIE predictions carry predObjId (shortest: the goal; others: an
/// object visible from the final viewpoint, −1 if none).
std::vector<eval::Prediction> runRuleAgent(RuleAgent agent, const eval::TaskData& data,
                                           uint64_t seed, int32_t batchSize = 64);

}  // namespace winnav::agents
