#pragma once
// Internal to winnav_train: greedy navigation of a whole split and its official scores.
#include <vector>

#include "AgentContext.h"
#include "winnav/eval/Submission.h"

namespace winnav::train::detail {

/// One prediction per instruction of `split`, in split order (batches of 16, greedy); REVERIE
/// predictions carry the grounding head's predObjId. With `biggestBox`, it gets the same
/// trajectories with the biggest box of the stop viewpoint as predObjId (REVERIE's
/// "navigate, then pick the biggest box" reference).
std::vector<eval::Prediction> runGreedy(const AgentContext& c, models::NavAgent& net, const AgentSplit& split,
                                        std::vector<eval::Prediction>* biggestBox = nullptr);
/// runGreedy scored with the official metrics of the split's task; REVERIE adds the
/// reference's grounding as rgs_biggest and rgspl_biggest.
AgentScores scoreSplit(const AgentContext& c, models::NavAgent& net, const AgentSplit& split);
/// "val_unseen SR 31.2 SPL 29.0 NE 7.70 nDTW 47.1" (REVERIE: "... SR, SPL, RGS, RGSPL"): one
/// validation's line.
std::string formatScores(const AgentScores& s);

}  // namespace winnav::train::detail
