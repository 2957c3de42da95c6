#pragma once
// Internal to winnav_train: one batch of episodes navigated by a NavAgent over sim::BatchEnv,
// in one of three modes — teacher forcing (the environment's teacher action is taken), sampling
// (actions drawn from the policy, for A2C and the history teacher) or greedy (evaluation). The
// agent's chosen slot becomes a route over the explored graph (a candidate: one hop; a history
// token: the jump back, hop by hop); WIN agents read their egocentric map (EgoMaps) at each
// decision.
#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "AgentContext.h"
#include "AgentLosses.h"
#include "EgoMaps.h"
#include "StepInput.h"
#include "winnav/agents/ExploredGraph.h"
#include "winnav/sim/BatchEnv.h"

namespace winnav::train::detail {

enum class RolloutMode { kTeacher, kSample, kGreedy };

struct RolloutResult {
  torch::Tensor loss;  ///< weighted sum of this pass's losses (undefined for greedy)
  double ilLoss = 0, rlLoss = 0, targetLoss = 0, historyLoss = 0, groundingLoss = 0;
  /// Fraction of episodes ending within 3 m of the goal (REVERIE: at a viewpoint that sees
  /// the goal object).
  double success = 0;
  /// REVERIE, per episode: the grounding head's choice among the objects of the viewpoint
  /// where the agent stopped (an episode cut by maxActions, whose last viewpoint no decision
  /// saw: its biggest box), and the biggest box there; −1 where that viewpoint sees none.
  std::vector<int64_t> predObjId, biggestObjId;
  /// Teacher forcing: the fraction of decisions where the agent's own choice (the argmax of
  /// its penalised logits, what greedy acting takes) is the teacher's action.
  double teacherAgreement = 0;
  std::vector<std::vector<sim::TrajectoryPoint>> trajectories;
};

class Rollout {
 public:
  /// The episodes `episodes` (indices into split) of `split`; `seed` drives the random maps.
  Rollout(const AgentContext& c, models::NavAgent& net, const AgentSplit& split, const std::vector<size_t>& episodes,
          RolloutMode mode, uint64_t seed);
  /// Runs every episode to its end (stop or maxActions).
  RolloutResult run();

 private:
  // Per-item episode bookkeeping.
  struct Item {
    const sim::Episode* ep = nullptr;
    std::optional<agents::ExploredGraph> explored;
    std::vector<float> histPrior;  // WIN + STP: the stop slot's room prior at each token
    std::vector<graph::NodeId> path;  // every hop, for nDTW
    int32_t goalCell = 0;
    bool blankMap = false;  // training with --map-dropout: this episode's map is all unknown
  };
  models::NavStepInput buildInput(int64_t cmax, const torch::Tensor& ego);
  torch::Tensor oscillationPenalty(int64_t historyTokens, int64_t actions) const;
  /// One decision of the model. With the model's shortcuts on, only the items still
  /// navigating are computed (state_ keeps their rows only, live_ says which); the outputs
  /// come back for the whole batch, ended items' logits masked and their value 0.
  models::NavStepOutput decide(const models::NavStepInput& in);

  const AgentContext& c_;
  models::NavAgent& net_;
  RolloutMode mode_;
  int32_t b_;
  bool stp_ = false, win_ = false, objects_ = false;
  const AgentSplit& split_;
  std::vector<std::vector<int64_t>> objIds_;  // REVERIE: this decision's object tokens per item
  std::vector<const std::vector<int64_t>*> instructions_;  // each item's word-piece ids
  std::unique_ptr<sim::BatchEnv> env_;
  std::vector<Item> items_;
  std::vector<ItemFrame> frames_;
  std::vector<ItemHistory> histories_;  // one token per decision (STP)
  std::vector<int32_t> roomType_;
  models::NavState state_;
  std::vector<int64_t> live_;  // the batch items state_'s rows stand for
  std::optional<EgoMaps> maps_;
  std::optional<EgoSectors> sectors_;
  std::optional<SceneMapAccumulator> scene_;
  int32_t t_ = 0;
};

}  // namespace winnav::train::detail
