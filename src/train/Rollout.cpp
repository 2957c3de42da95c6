#include "Rollout.h"

#include <algorithm>
#include <cmath>

#include "winnav/core/Error.h"
#include "winnav/core/PhaseClock.h"
#include "winnav/core/Rng.h"
#include "winnav/core/ViewGrid.h"
#include "winnav/eval/Metrics.h"
#include "winnav/eval/Reward.h"

namespace winnav::train::detail {
namespace {
constexpr uint64_t kMapDropoutSalt = 0x6d61702d64726f70ull;  // "map-drop"
}  // namespace

Rollout::Rollout(const AgentContext& c, models::NavAgent& net, const AgentSplit& split,
                 const std::vector<size_t>& episodes, RolloutMode mode, uint64_t seed)
    : c_(c), net_(net), mode_(mode), b_(static_cast<int32_t>(episodes.size())), split_(split) {
  const phases::PhaseScope phase("rollout: episodes and instructions");
  const models::NavAgentOptions& o = net_->options();
  const SceneGrid sceneGrid{o.sceneGrid, o.sceneSpacingM};
  stp_ = models::usesStp(c_.config.agent);
  win_ = models::usesLocality(c_.config.agent);
  objects_ = o.objects;
  WINNAV_CHECK(!objects_ || split.task.objects.has_value(), split.task.episodesFile.string(),
               ": the agent has object tokens, but the split has no REVERIE objects");
  sim::EnvConfig ec;
  ec.batchSize = b_;
  ec.maxActions = c_.config.maxActions;
  env_ = std::make_unique<sim::BatchEnv>(split.task.graphs, *split.task.tables, ec);
  std::vector<const sim::Episode*> eps;
  for (size_t e : episodes) eps.push_back(&split.task.episodes[e]);
  env_->reset(eps);
  items_.resize(static_cast<size_t>(b_));
  frames_.resize(static_cast<size_t>(b_));
  histories_.resize(static_cast<size_t>(b_));
  for (int32_t b = 0; b < b_; ++b) {
    Item& it = items_[b];
    ItemFrame& fr = frames_[b];
    it.ep = eps[b];
    fr.graph = &split.task.graphs.graph(it.ep->scanIndex);
    fr.scanIndex = it.ep->scanIndex;
    it.explored.emplace(*fr.graph);
    fr.start = fr.graph->position(it.ep->start);
    fr.startHeadingRad = env_->observation().headingRad[b];
    it.path.push_back(it.ep->start);
    if (it.ep->hasReference()) {
      const graph::Vec3& goal = fr.graph->position(it.ep->goal);
      it.goalCell = sceneGrid.cellOf(goal.x - fr.start.x, goal.y - fr.start.y);
    }
  }
  // Instructions, padded.
  size_t longest = 0;
  for (size_t e : episodes) longest = std::max(longest, split.ids[e].size());
  torch::Tensor ids = torch::full({b_, static_cast<int64_t>(longest)}, c_.tokenizer->padId(), torch::kInt64);
  torch::Tensor mask = torch::zeros({b_, static_cast<int64_t>(longest)}, torch::kBool);
  for (int32_t b = 0; b < b_; ++b) {
    const auto& v = split.ids[episodes[b]];
    instructions_.push_back(&v);
    roomType_.push_back(split.roomType[episodes[b]]);
    for (size_t k = 0; k < v.size(); ++k) {
      ids[b][static_cast<int64_t>(k)] = v[k];
      mask[b][static_cast<int64_t>(k)] = true;
    }
  }
  state_ = net_->start(ids.to(c_.device), mask.to(c_.device));
  for (int32_t b = 0; b < b_; ++b) live_.push_back(b);
  if (win_) {
    const EgoGrid egoGrid{c_.mapConfig.grid, c_.mapConfig.cellM};
    maps_.emplace(c_, b_, seed);
    if (mode_ != RolloutMode::kGreedy && c_.config.mapDropout > 0) {
      // Its own stream (item b of this seed), so the random maps' draws stay what they were.
      for (int32_t b = 0; b < b_; ++b) {
        items_[b].blankMap = Rng::forItem(seed ^ kMapDropoutSalt, static_cast<uint64_t>(b)).uniform() < c_.config.mapDropout;
      }
    }
    sectors_.emplace(egoGrid);
    if (c_.config.agent == models::AgentKind::kWinStp) scene_.emplace(b_, egoGrid, sceneGrid);
  }
}

models::NavStepInput Rollout::buildInput(int64_t cmax, const torch::Tensor& ego) {
  const phases::PhaseScope phase("rollout: step input (tokens, maps onto the grid)");
  const sim::BatchObservation& obs = env_->observation();
  models::NavStepInput in;
  fillObservationTokens(in, obs, frames_, *c_.store, cmax);
  if (objects_) {
    fillObjectTokens(in, obs, frames_, *split_.task.objects, split_.objectWords, c_.config.maxObjects, instructions_,
                     objIds_);
    if (c_.stopNeedsMention && mode_ == RolloutMode::kGreedy) maskStopsWithoutMention(in);
    for (torch::Tensor* t : {&in.objFeat, &in.objAngle, &in.objName, &in.objMask}) *t = t->to(c_.device);
  }
  const torch::Tensor egoC = win_ ? ego.contiguous() : ego;
  torch::Tensor roomPrior;
  if (win_) {
    roomPrior = fillViewRooms(in.viewRoom, obs, frames_, egoC, *sectors_, cmax, roomType_);
    in.viewRoom = in.viewRoom.to(c_.device);
    in.roomPrior = roomPrior.to(c_.device);
  }
  if (!stp_) return in;
  // This decision's history token, and the explored graph grows by the current node.
  for (int32_t b = 0; b < b_; ++b) {
    Item& it = items_[b];
    histories_[b].nodes.push_back(obs.node[b]);
    histories_[b].valid.push_back(obs.active[b]);
    if (win_) it.histPrior.push_back(roomPrior.accessor<float, 2>()[b][0]);
    if (obs.active[b]) it.explored->visit(obs.node[b]);
  }
  fillHistoryTokens(in, obs, frames_, histories_, *c_.store, t_);
  for (torch::Tensor* t : {&in.histFeat, &in.histAngle, &in.histPos, &in.step, &in.histValid, &in.histAdjacency,
                           &in.histAction}) {
    *t = t->to(c_.device);
  }
  if (!scene_) return in;
  const int64_t n = t_ + 1;
  in.histPrior = torch::ones({b_, n});
  for (int32_t b = 0; b < b_; ++b) {
    std::copy(items_[b].histPrior.begin(), items_[b].histPrior.end(), in.histPrior[b].data_ptr<float>());
  }
  in.histPrior = in.histPrior.to(c_.device);
  const int64_t cells = egoC.size(1);
  for (int32_t b = 0; b < b_; ++b) {
    if (!obs.active[b]) continue;
    const graph::Vec3& here = frames_[b].graph->position(obs.node[b]);
    scene_->add(b, here, snapHeadingRad(obs.headingRad[b]), frames_[b].start,
                egoC.data_ptr<float>() + b * cells * kMapClasses);
  }
  in.sceneMap = scene_->map(roomType_).to(c_.device);
  return in;
}

torch::Tensor Rollout::oscillationPenalty(int64_t historyTokens, int64_t actions) const {
  const sim::BatchObservation& obs = env_->observation();
  torch::Tensor penalty = torch::zeros({b_, actions});
  auto pa = penalty.accessor<float, 2>();
  for (int32_t b = 0; b < b_; ++b) {
    if (!obs.active[b]) continue;
    const Item& it = items_[b];
    const graph::NodeId here = obs.node[b];
    for (int64_t k = 0; k < historyTokens; ++k) {
      if (histories_[b].valid[k]) {
        pa[b][k] = static_cast<float>(it.explored->oscillationPenalty(here, histories_[b].nodes[k]));
      }
    }
    for (int32_t k = 0; k < obs.numCandidates[b]; ++k) {
      const graph::NodeId cn = obs.candNode[static_cast<size_t>(b) * obs.maxCandidates + k];
      if (it.explored->historyIndex(cn) >= 0) {
        pa[b][historyTokens + 1 + k] = static_cast<float>(it.explored->oscillationPenalty(here, cn));
      }
    }
  }
  return penalty;
}

models::NavStepOutput Rollout::decide(const models::NavStepInput& in) {
  if (!net_->shortcuts()) return net_->step(in, state_);
  const sim::BatchObservation& obs = env_->observation();
  std::vector<int64_t> live, keep;  // batch items still navigating; their rows in state_
  for (size_t k = 0; k < live_.size(); ++k) {
    if (obs.active[live_[k]]) {
      live.push_back(live_[k]);
      keep.push_back(static_cast<int64_t>(k));
    }
  }
  if (live.size() < live_.size()) {
    state_ = state_.rows(torch::tensor(keep, torch::kInt64));
    live_ = std::move(live);
  }
  if (static_cast<int32_t>(live_.size()) == b_) return net_->step(in, state_);
  const torch::Tensor index = torch::tensor(live_, torch::kInt64).to(c_.device);
  models::NavStepOutput part = net_->step(in.rows(index), state_);
  models::NavStepOutput out = part;
  const int64_t b = b_;
  out.logits = torch::full({b, part.logits.size(1)}, models::kMaskedLogit, part.logits.options())
                   .index_copy(0, index, part.logits);
  out.value = torch::zeros({b}, part.value.options()).index_copy(0, index, part.value);
  if (part.objectLogits.defined()) {
    out.objectLogits = torch::full({b, part.objectLogits.size(1)}, models::kMaskedLogit, part.objectLogits.options())
                           .index_copy(0, index, part.objectLogits);
  }
  if (part.targetLogits.defined()) {
    out.targetLogits =
        torch::zeros({b, part.targetLogits.size(1)}, part.targetLogits.options()).index_copy(0, index, part.targetLogits);
  }
  return out;
}

RolloutResult Rollout::run() {
  const phases::PhaseScope phase("rollout: acting, teacher, losses, env");
  const sim::BatchObservation& obs = env_->observation();
  const bool train = mode_ != RolloutMode::kGreedy;
  const AgentTrainConfig& cfg = c_.config;
  torch::Tensor il = torch::zeros({}, torch::TensorOptions().device(c_.device));
  torch::Tensor target = il.clone(), history = il.clone(), ground = il.clone();
  std::vector<int64_t> predObj(static_cast<size_t>(b_), -1);
  SampledDecisions sampled;
  std::vector<std::vector<graph::NodeId>> routes(static_cast<size_t>(b_));
  std::vector<uint8_t> stopped(static_cast<size_t>(b_), 0);
  int64_t agreed = 0, decisions = 0;  // teacher forcing: the agent's own choice was the teacher's
  for (t_ = 0; !env_->allDone(); ++t_) {
    int64_t cmax = 0;
    for (int32_t b = 0; b < b_; ++b) cmax = std::max<int64_t>(cmax, obs.active[b] ? obs.numCandidates[b] : 0);
    torch::Tensor ego;
    if (win_) {
      const phases::PhaseScope predictor("rollout: map source (Locality Predictor)");
      ego = maps_->next(obs, frames_);
      for (int32_t b = 0; b < b_; ++b) {
        if (items_[b].blankMap) ego[b].zero_();
      }
    }
    models::NavStepInput in = buildInput(cmax, ego);
    for (torch::Tensor* t : {&in.obsFeat, &in.obsAngle, &in.obsType, &in.obsPos, &in.obsMask, &in.obsAction}) {
      *t = t->to(c_.device);
    }
    const models::NavStepOutput out = decide(in);
    const int64_t n = out.historyTokens, a = out.logits.size(1);
    // Anti-oscillation penalty of the global action space (STP). It shapes what is chosen;
    // the imitation losses read the unpenalised logits, so that a teacher target the penalty
    // pushes to −100 does not dominate the loss (a pitfall of the reference code).
    torch::Tensor logits = out.logits;
    if (stp_) logits = logits - oscillationPenalty(n, a).to(c_.device);
    // The teacher's slot per item, and the active mask.
    torch::Tensor teacher = torch::full({b_}, kIgnore, torch::kInt64);
    torch::Tensor goalCells = torch::full({b_}, kIgnore, torch::kInt64);
    std::vector<float> activeRow(static_cast<size_t>(b_), 0.0f);
    for (int32_t b = 0; b < b_; ++b) {
      if (!obs.active[b]) continue;
      activeRow[b] = 1.0f;
      if (!items_[b].ep->hasReference()) continue;
      const int32_t ta = obs.teacherAction[b];
      teacher[b] = n + (ta == sim::kStopAction ? 0 : 1 + ta);
      goalCells[b] = items_[b].goalCell;
    }
    const torch::Tensor teacherDev = teacher.to(c_.device);
    if (train && mode_ == RolloutMode::kTeacher) il = il + summedCrossEntropy(out.logits, teacherDev);
    if (train && stp_) target = target + summedCrossEntropy(out.targetLogits, goalCells.to(c_.device));
    if (train && objects_ && out.objectLogits.size(1) > 0) {
      // Grounding: the goal object's token wherever it is among this viewpoint's.
      torch::Tensor goalObj = torch::full({b_}, kIgnore, torch::kInt64);
      for (int32_t b = 0; b < b_; ++b) {
        if (!obs.active[b] || !items_[b].ep->objId) continue;
        const auto& ids = objIds_[b];
        const auto at = std::find(ids.begin(), ids.end(), *items_[b].ep->objId);
        if (at != ids.end()) goalObj[b] = at - ids.begin();
      }
      ground = ground + summedCrossEntropy(out.objectLogits, goalObj.to(c_.device));
    }
    // Choose.
    torch::Tensor chosen;
    if (mode_ == RolloutMode::kTeacher) {
      chosen = teacher.clamp_min(0);
      const torch::Tensor own = logits.detach().argmax(1).to(torch::kCPU);
      const auto ownA = own.accessor<int64_t, 1>();
      const auto teacherA = teacher.accessor<int64_t, 1>();
      for (int32_t b = 0; b < b_; ++b) {
        if (teacherA[b] == kIgnore) continue;
        agreed += ownA[b] == teacherA[b] ? 1 : 0;
        ++decisions;
      }
    } else if (mode_ == RolloutMode::kSample) {
      chosen = torch::multinomial(torch::softmax(logits.detach(), 1), 1).squeeze(1).to(torch::kCPU);
    } else {
      chosen = logits.argmax(1).to(torch::kCPU);
    }
    if (mode_ == RolloutMode::kSample) {
      const torch::Tensor logp = torch::log_softmax(logits, 1);
      sampled.logProbs.push_back(logp.gather(1, chosen.to(c_.device).unsqueeze(1)).squeeze(1));
      sampled.entropies.push_back(-(logp.exp() * logp).sum(1));
      sampled.values.push_back(out.value);
      sampled.active.push_back(activeRow);
      if (cfg.historyTeacherWeight > 0) {
        // History teacher (TD-STP): the allowed action whose node lies furthest along the
        // reference path; when none is on it, the one nearest the goal. Stop wins ties.
        torch::Tensor ht = torch::full({b_}, kIgnore, torch::kInt64);
        const torch::Tensor allowed = (out.logits > models::kMaskedLogit / 2).to(torch::kCPU);
        auto al = allowed.accessor<bool, 2>();
        for (int32_t b = 0; b < b_; ++b) {
          const Item& it = items_[b];
          if (!obs.active[b] || !it.ep->hasReference()) continue;
          std::vector<std::pair<int64_t, graph::NodeId>> options{{n, obs.node[b]}};  // stop first
          for (int64_t k = 0; k < n; ++k) {
            if (al[b][k]) options.emplace_back(k, histories_[b].nodes[k]);
          }
          for (int32_t k = 0; k < obs.numCandidates[b]; ++k) {
            if (al[b][n + 1 + k]) options.emplace_back(n + 1 + k, obs.candNode[static_cast<size_t>(b) * obs.maxCandidates + k]);
          }
          const graph::NavGraph& g = *frames_[b].graph;
          ht[b] = historyTeacherTarget(options, it.ep->path,
                                       [&](graph::NodeId node) { return g.distanceM(node, it.ep->goal); });
        }
        history = history + summedCrossEntropy(out.logits, ht.to(c_.device));
      }
    }
    // Act: a slot becomes a route over the explored graph.
    auto ch = chosen.accessor<int64_t, 1>();
    std::vector<double> distBefore(static_cast<size_t>(b_), 0), ndtwBefore(static_cast<size_t>(b_), 0);
    for (int32_t b = 0; b < b_; ++b) {
      routes[b].clear();
      if (!obs.active[b]) continue;
      Item& it = items_[b];
      const graph::NavGraph& g = *frames_[b].graph;
      const graph::NodeId here = obs.node[b];
      const int64_t slot = ch[b];
      if (it.ep->hasReference()) {
        distBefore[b] = g.distanceM(here, it.ep->goal);
        ndtwBefore[b] = eval::scoreR2R(g, it.path, it.ep->path).ndtw;
      }
      if (slot < n) {
        const graph::NodeId to = histories_[b].nodes[slot];
        routes[b] = it.explored->route(here, to);
        it.explored->recordJumpBack(here, to);
      } else if (slot > n) {
        routes[b] = {obs.candNode[static_cast<size_t>(b) * obs.maxCandidates + (slot - n - 1)]};
      } else {
        stopped[b] = 1;
        if (objects_ && !objIds_[b].empty()) {
          // The stop viewpoint's objects are this decision's tokens.
          const int64_t best = out.objectLogits[b].argmax().item<int64_t>();
          predObj[b] = objIds_[b][static_cast<size_t>(best)];
        }
      }
      if (!routes[b].empty()) {
        // The predictor's next previous-move input: the last hop against the heading before it.
        const graph::Vec3& from = g.position(routes[b].size() > 1 ? routes[b][routes[b].size() - 2] : here);
        const graph::Vec3& to = g.position(routes[b].back());
        const double move = std::atan2(to.x - from.x, to.y - from.y);
        if (maps_) maps_->moved(b, move - snapHeadingRad(obs.headingRad[b]));
        for (graph::NodeId hop : routes[b]) it.path.push_back(hop);
      }
    }
    std::vector<uint8_t> wasActive(obs.active.begin(), obs.active.end());
    env_->stepRoutes(routes);
    if (mode_ == RolloutMode::kSample) {
      std::vector<float> r(static_cast<size_t>(b_), 0.0f);
      for (int32_t b = 0; b < b_; ++b) {
        const Item& it = items_[b];
        if (!wasActive[b] || !it.ep->hasReference()) continue;
        const graph::NavGraph& g = *frames_[b].graph;
        eval::RewardInput ri;
        ri.stopped = routes[b].empty();
        ri.distanceBeforeM = distBefore[b];
        ri.distanceAfterM = g.distanceM(it.path.back(), it.ep->goal);
        ri.ndtwBefore = ndtwBefore[b];
        ri.ndtwAfter = ri.stopped ? ndtwBefore[b] : eval::scoreR2R(g, it.path, it.ep->path).ndtw;
        r[b] = static_cast<float>(eval::stepReward(ri));
      }
      sampled.rewards.push_back(r);
    }
  }
  RolloutResult res;
  double successes = 0;
  for (int32_t b = 0; b < b_; ++b) {
    res.trajectories.push_back(env_->trajectory(b));
    const Item& it = items_[b];
    if (objects_) {
      const graph::NodeId last = it.path.back();
      const int64_t biggest = split_.task.objects->biggestObject(it.ep->scanIndex, last);
      res.biggestObjId.push_back(biggest);
      res.predObjId.push_back(stopped[b] ? predObj[b] : biggest);
      if (it.ep->objId) {
        const auto& goals = split_.task.objects->goalNodes(it.ep->scanIndex, *it.ep->objId);
        successes += std::binary_search(goals.begin(), goals.end(), last) ? 1 : 0;
      }
    } else if (it.ep->hasReference() &&
               frames_[b].graph->distanceM(it.path.back(), it.ep->goal) < eval::kSuccessRadiusM) {
      ++successes;
    }
  }
  res.success = successes / b_;
  res.teacherAgreement = decisions > 0 ? static_cast<double>(agreed) / static_cast<double>(decisions) : 0.0;
  if (!train) return res;
  torch::Tensor loss = cfg.targetWeight * target + cfg.groundingWeight * ground;
  res.targetLoss = target.item<double>();
  res.groundingLoss = ground.item<double>();
  if (mode_ == RolloutMode::kTeacher) {
    loss = loss + cfg.ilWeight * il;
    res.ilLoss = il.item<double>();
  } else {
    const torch::Tensor rl = a2cLoss(sampled, stopped, cfg.gamma, cfg.entropyWeight, il.options());
    loss = loss + cfg.rlWeight * rl + cfg.historyTeacherWeight * history;
    res.rlLoss = rl.item<double>();
    res.historyLoss = history.item<double>();
  }
  res.loss = loss;
  return res;
}

}  // namespace winnav::train::detail
