#include "winnav/sim/BatchEnv.h"

#include <cmath>

#include "winnav/core/Error.h"

namespace winnav::sim {

void EnvConfig::validate() const { validateFields(*this, "env config"); }

BatchEnv::BatchEnv(const graph::GraphSet& graphs, const CandidateTable& tables,
                   const EnvConfig& config)
    : graphs_(graphs), tables_(tables), config_(config) {
  config_.validate();
  const auto b = static_cast<size_t>(config_.batchSize);
  obs_.batchSize = config_.batchSize;
  obs_.maxCandidates = std::max(1, graphs.maxDegree());
  const size_t bc = b * static_cast<size_t>(obs_.maxCandidates);
  obs_.active.assign(b, 0);
  obs_.scanIndex.assign(b, 0);
  obs_.node.assign(b, graph::kInvalidNode);
  obs_.viewIndex.assign(b, 0);
  obs_.headingRad.assign(b, 0);
  obs_.elevationRad.assign(b, 0);
  obs_.numCandidates.assign(b, 0);
  obs_.teacherAction.assign(b, kStopAction);
  obs_.distanceToGoalM.assign(b, 0);
  obs_.candNode.assign(bc, graph::kInvalidNode);
  obs_.candPointId.assign(bc, 0);
  obs_.candHeadingRad.assign(bc, 0);
  obs_.candElevationRad.assign(bc, 0);
  obs_.candAngularDistRad.assign(bc, 0);
  episodes_.assign(b, nullptr);
  states_.assign(b, ViewState{});
  actionsTaken_.assign(b, 0);
  trajectories_.resize(b);
  // Room for the whole action budget even if every action is the longest multi-hop move, so
  // that stepping never reallocates.
  const size_t capacity =
      static_cast<size_t>(config_.maxActions) * std::max(1, graphs.maxPathHops()) + 1;
  for (auto& t : trajectories_) t.reserve(capacity);
  targets_.assign(b, graph::kInvalidNode);
}

void BatchEnv::reset(const std::vector<const Episode*>& episodes) {
  WINNAV_CHECK(static_cast<int32_t>(episodes.size()) <= config_.batchSize, "env: ", episodes.size(),
               " episodes do not fit a batch of ", config_.batchSize);
  for (int32_t b = 0; b < config_.batchSize; ++b) {
    const Episode* ep = b < static_cast<int32_t>(episodes.size()) ? episodes[b] : nullptr;
    episodes_[b] = ep;
    actionsTaken_[b] = 0;
    trajectories_[b].clear();
    obs_.active[b] = ep != nullptr;
    if (ep == nullptr) {
      obs_.numCandidates[b] = 0;
      continue;
    }
    states_[b] = snapToView(ep->start, ep->headingRad, 0.0);
    obs_.scanIndex[b] = ep->scanIndex;
    trajectories_[b].push_back({ep->start, static_cast<float>(states_[b].headingRad),
                                static_cast<float>(states_[b].elevationRad)});
    refresh(b);
  }
}

void BatchEnv::refresh(int32_t b) {
  const ViewState& s = states_[b];
  obs_.node[b] = s.node;
  obs_.viewIndex[b] = s.viewIndex;
  obs_.headingRad[b] = static_cast<float>(s.headingRad);
  obs_.elevationRad[b] = static_cast<float>(s.elevationRad);
  const Range<Candidate> cands = tables_.scan(obs_.scanIndex[b]).candidates(s.node);
  const size_t base = static_cast<size_t>(b) * obs_.maxCandidates;
  obs_.numCandidates[b] = static_cast<int32_t>(cands.size());
  const Episode* ep = episodes_[b];
  const graph::NavGraph& g = graphs_.graph(obs_.scanIndex[b]);
  const graph::NodeId towards =
      ep->hasReference() && s.node != ep->goal ? g.nextHop(s.node, ep->goal) : graph::kInvalidNode;
  obs_.teacherAction[b] = kStopAction;
  obs_.distanceToGoalM[b] =
      ep->hasReference() ? static_cast<float>(g.distanceM(s.node, ep->goal)) : 0.f;
  for (size_t c = 0; c < cands.size(); ++c) {
    const Candidate cand = rebase(cands[c], s.headingRad);
    obs_.candNode[base + c] = cand.node;
    obs_.candPointId[base + c] = cand.pointId;
    obs_.candHeadingRad[base + c] = cand.headingRad;
    obs_.candElevationRad[base + c] = cand.elevationRad;
    obs_.candAngularDistRad[base + c] = cand.angularDistanceRad;
    if (cand.node == towards) obs_.teacherAction[b] = static_cast<int32_t>(c);
  }
}

void BatchEnv::moveOneHop(int32_t b, graph::NodeId next) {
  // As HAMT's make_equiv_action: turn to the view the neighbour is attached to, then move;
  // the agent keeps that view's heading and elevation.
  ViewState& s = states_[b];
  const Range<Candidate> cands = tables_.scan(obs_.scanIndex[b]).candidates(s.node);
  const Candidate* hit = nullptr;
  for (const Candidate& c : cands) {
    if (c.node == next) hit = &c;
  }
  // The camera check guarantees every neighbour is some view's candidate.
  WINNAV_CHECK(hit != nullptr, "env: item ", b, ": node ", next, " is not a candidate of node ",
               s.node);
  s.viewIndex = hit->pointId;
  s.headingRad = viewHeadingRad(hit->pointId);
  s.elevationRad = viewElevationRad(hit->pointId);
  s.node = next;
  trajectories_[b].push_back(
      {next, static_cast<float>(s.headingRad), static_cast<float>(s.elevationRad)});
}

void BatchEnv::step(const int32_t* actions) {
  for (int32_t b = 0; b < config_.batchSize; ++b) {
    targets_[b] = graph::kInvalidNode;
    if (!obs_.active[b] || actions[b] == kStopAction) continue;
    WINNAV_CHECK(actions[b] >= 0 && actions[b] < obs_.numCandidates[b], "env: item ", b,
                 ": action ", actions[b], " is not a candidate index (0..",
                 obs_.numCandidates[b] - 1, ") or stop (-1)");
    targets_[b] = obs_.candNode[static_cast<size_t>(b) * obs_.maxCandidates + actions[b]];
  }
  stepTo(targets_.data());
}

void BatchEnv::stepTo(const graph::NodeId* targets) {
  // Check every target before anything moves, so a bad one leaves the batch untouched.
  for (int32_t b = 0; b < config_.batchSize; ++b) {
    const graph::NodeId target = targets[b];
    if (!obs_.active[b] || target == graph::kInvalidNode || target == states_[b].node) continue;
    const graph::NavGraph& g = graphs_.graph(obs_.scanIndex[b]);
    WINNAV_CHECK(
        target >= 0 && target < g.numNodes() && std::isfinite(g.distanceM(states_[b].node, target)),
        "env: item ", b, ": target node ", target, " is not reachable in scan '", g.scan(), "'");
  }
  for (int32_t b = 0; b < config_.batchSize; ++b) {
    if (!obs_.active[b]) continue;
    const graph::NodeId target = targets[b];
    ++actionsTaken_[b];
    if (target == graph::kInvalidNode || target == states_[b].node) {
      obs_.active[b] = 0;  // stop
      continue;
    }
    const graph::NavGraph& g = graphs_.graph(obs_.scanIndex[b]);
    while (states_[b].node != target) moveOneHop(b, g.nextHop(states_[b].node, target));
    if (actionsTaken_[b] >= config_.maxActions) obs_.active[b] = 0;
    refresh(b);
  }
}

void BatchEnv::stepRoutes(const std::vector<std::vector<graph::NodeId>>& routes) {
  WINNAV_CHECK(static_cast<int32_t>(routes.size()) == config_.batchSize, "env: ", routes.size(),
               " routes for a batch of ", config_.batchSize);
  for (int32_t b = 0; b < config_.batchSize; ++b) {
    if (!obs_.active[b]) continue;
    const graph::NavGraph& g = graphs_.graph(obs_.scanIndex[b]);
    graph::NodeId at = states_[b].node;
    for (size_t k = 0; k < routes[b].size(); ++k) {
      const graph::NodeId next = routes[b][k];
      WINNAV_CHECK(next >= 0 && next < g.numNodes() && g.isEdge(at, next), "env: item ", b, ": hop ", k,
                   " of the route, ", at, " -> ", next, ", is not an edge of scan '", g.scan(), "'");
      at = next;
    }
  }
  for (int32_t b = 0; b < config_.batchSize; ++b) {
    if (!obs_.active[b]) continue;
    ++actionsTaken_[b];
    if (routes[b].empty()) {
      obs_.active[b] = 0;  // stop
      continue;
    }
    for (const graph::NodeId next : routes[b]) moveOneHop(b, next);
    if (actionsTaken_[b] >= config_.maxActions) obs_.active[b] = 0;
    refresh(b);
  }
}

bool BatchEnv::allDone() const { return numActive() == 0; }

int32_t BatchEnv::numActive() const {
  int32_t n = 0;
  for (uint8_t a : obs_.active) n += a;
  return n;
}

}  // namespace winnav::sim
