#include "winnav/bench/NaiveEnv.h"

#include <cmath>
#include <map>

namespace winnav::bench {

NaiveEnv::NaiveEnv(const graph::NavGraph& graph, const sim::CameraConfig& camera)
    : graph_(graph), camera_(camera) {}

void NaiveEnv::reset(const sim::Episode& episode) {
  episode_ = &episode;
  state_ = sim::snapToView(episode.start, episode.headingRad, 0.0);
  done_ = false;
  trajectory_.clear();
  trajectory_.push_back({state_.node, static_cast<float>(state_.headingRad),
                         static_cast<float>(state_.elevationRad)});
}

std::vector<sim::Candidate> NaiveEnv::candidates() const {
  // Deliberately the slow way: per-view navigable lists rebuilt from the graph every call and
  // a map keyed by viewpoint id strings, like make_candidate without its cache.
  std::map<std::string, sim::Candidate> byId;
  std::vector<std::string> order;
  for (int32_t ix = 0; ix < kNumViews; ++ix) {
    std::vector<sim::NavigableLocation> locations;
    sim::computeNavigable(graph_, state_.node, viewHeadingRad(ix), viewElevationRad(ix),
                          camera_, locations);
    for (size_t j = 1; j < locations.size(); ++j) {
      const auto& loc = locations[j];
      const std::string id = graph_.viewpointId(loc.node);
      const float distance = std::sqrt(loc.relHeadingRad * loc.relHeadingRad +
                                       loc.relElevationRad * loc.relElevationRad);
      auto it = byId.find(id);
      if (it != byId.end() && !(distance < it->second.angularDistanceRad)) continue;
      sim::Candidate c;
      c.node = loc.node;
      c.pointId = ix;
      c.navIndex = static_cast<int32_t>(j);
      c.headingRad = static_cast<float>(viewHeadingRad(ix) + loc.relHeadingRad);
      c.elevationRad = static_cast<float>(viewElevationRad(ix) + loc.relElevationRad);
      c.angularDistanceRad = distance;
      if (it == byId.end()) order.push_back(id);
      byId[id] = c;
    }
  }
  std::vector<sim::Candidate> out;
  for (const auto& id : order) out.push_back(sim::rebase(byId[id], state_.headingRad));
  return out;
}

int32_t NaiveEnv::teacher(const std::vector<sim::Candidate>& cands) const {
  if (!episode_->hasReference() || state_.node == episode_->goal) return sim::kStopAction;
  const graph::NodeId next = graph_.nextHop(state_.node, episode_->goal);
  for (size_t c = 0; c < cands.size(); ++c) {
    if (cands[c].node == next) return static_cast<int32_t>(c);
  }
  return sim::kStopAction;
}

void NaiveEnv::step(int32_t index, const std::vector<sim::Candidate>& cands) {
  if (done_) return;
  if (index == sim::kStopAction) {
    done_ = true;
    return;
  }
  const sim::Candidate& c = cands[static_cast<size_t>(index)];
  state_.viewIndex = c.pointId;
  state_.headingRad = viewHeadingRad(c.pointId);
  state_.elevationRad = viewElevationRad(c.pointId);
  state_.node = c.node;
  trajectory_.push_back({state_.node, static_cast<float>(state_.headingRad),
                         static_cast<float>(state_.elevationRad)});
}

}  // namespace winnav::bench
