#pragma once
/// A batch of N agents stepping together over R2R/REVERIE episodes with Matterport3D
/// discretized semantics. Observations are flat row-major buffers sized once for the worst
/// case ([B] and [B, maxCandidates]); stepping allocates nothing (trajectories reserve room
/// for the configured action budget).
#include <cstdint>
#include <vector>

#include "winnav/core/Fields.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/sim/CandidateTable.h"
#include "winnav/sim/EpisodeSet.h"

namespace winnav::sim {

/// Action value meaning "stop here".
constexpr int32_t kStopAction = -1;

struct EnvConfig {
  int32_t batchSize = 8;
  /// Decisions per episode before it ends without a stop (HAMT's max_action_len = 15).
  int32_t maxActions = 15;
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("batchSize", "episodes stepped together").atLeast(1), c.batchSize);
    visit(Field("maxActions", "decisions per episode before it ends without a stop").atLeast(1), c.maxActions);
  }
  /// Throws Error naming the field for a value out of range.
  void validate() const;
};

/// One recorded pose, as in a submission trajectory entry.
struct TrajectoryPoint {
  graph::NodeId node = graph::kInvalidNode;
  float headingRad = 0;
  float elevationRad = 0;
};

/// Observation of the whole batch. Item b's candidates occupy slots
/// [b·maxCandidates, b·maxCandidates + numCandidates[b]); headings are relative to the agent's
/// heading (see rebase()).
struct BatchObservation {
  int32_t batchSize = 0;
  int32_t maxCandidates = 0;
  std::vector<uint8_t> active;         ///< [B] holds an episode that has not ended
  std::vector<int32_t> scanIndex;      ///< [B]
  std::vector<graph::NodeId> node;     ///< [B]
  std::vector<int32_t> viewIndex;      ///< [B]
  std::vector<float> headingRad;       ///< [B]
  std::vector<float> elevationRad;     ///< [B]
  std::vector<int32_t> numCandidates;  ///< [B]
  /// [B] teacher action: the candidate on a shortest path to the goal, kStopAction at the
  /// goal (or when the episode has no goal).
  std::vector<int32_t> teacherAction;
  std::vector<float> distanceToGoalM;     ///< [B] shortest-path distance, 0 without goal
  std::vector<graph::NodeId> candNode;    ///< [B·C]
  std::vector<int32_t> candPointId;       ///< [B·C]
  std::vector<float> candHeadingRad;      ///< [B·C]
  std::vector<float> candElevationRad;    ///< [B·C]
  std::vector<float> candAngularDistRad;  ///< [B·C]
};

class BatchEnv {
 public:
  /// The graphs and tables must outlive the environment.
  BatchEnv(const graph::GraphSet& graphs, const CandidateTable& tables, const EnvConfig& config);

  /// Starts up to batchSize episodes (items beyond episodes.size() stay inactive). Each agent
  /// starts at the episode start, heading snapped to the nearest view, elevation 0.
  void reset(const std::vector<const Episode*>& episodes);

  /// One decision per item: a candidate index in [0, numCandidates[b]) or kStopAction.
  /// Inactive items ignore theirs. Throws Error on an out-of-range candidate index.
  void step(const int32_t* actions);
  /// One decision per item as a target node (global action space): the current node or
  /// kInvalidNode stops; any other node is reached hop by hop along a shortest path, each hop
  /// recorded. Throws Error when the target is unreachable.
  void stepTo(const graph::NodeId* targets);
  /// One decision per item as an explicit route (the global action space of a planner that
  /// knows only the explored graph): an empty route stops; otherwise routes[b] lists the nodes
  /// after the current one, each a navigation-graph neighbour of the one before, and every hop
  /// is recorded. Throws Error, with nothing moved, when a route is not a chain of edges.
  void stepRoutes(const std::vector<std::vector<graph::NodeId>>& routes);

  const BatchObservation& observation() const { return obs_; }
  bool allDone() const;
  int32_t numActive() const;
  /// Decisions taken by item b.
  int32_t actionsTaken(int32_t b) const { return actionsTaken_[b]; }
  /// Poses of item b since reset, start first, one entry per hop.
  const std::vector<TrajectoryPoint>& trajectory(int32_t b) const { return trajectories_[b]; }
  const Episode* episode(int32_t b) const { return episodes_[b]; }
  const EnvConfig& config() const { return config_; }

 private:
  void moveOneHop(int32_t b, graph::NodeId next);
  void refresh(int32_t b);

  const graph::GraphSet& graphs_;
  const CandidateTable& tables_;
  EnvConfig config_;
  BatchObservation obs_;
  std::vector<const Episode*> episodes_;
  std::vector<ViewState> states_;
  std::vector<int32_t> actionsTaken_;
  std::vector<std::vector<TrajectoryPoint>> trajectories_;
  std::vector<graph::NodeId> targets_;
};

}  // namespace winnav::sim
