#pragma once
// Internal to winnav_train: greedy navigation of a whole split and its official scores.
#include <vector>

#include "AgentContext.h"
#include "winnav/eval/Submission.h"

namespace winnav::train::detail {

/// One prediction per instruction of `split`, in split order (batches of 16, greedy).
std::vector<eval::Prediction> runGreedy(const AgentContext& c, models::NavAgent& net, const AgentSplit& split);
/// runGreedy scored with the official R2R metrics.
AgentScores scoreSplit(const AgentContext& c, models::NavAgent& net, const AgentSplit& split);
/// "val_unseen SR 31.2 SPL 29.0 NE 7.70 nDTW 47.1": one validation's line.
std::string formatScores(const AgentScores& s);

}  // namespace winnav::train::detail
