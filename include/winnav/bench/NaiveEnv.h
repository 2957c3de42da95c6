#pragma once
/// The reference the batched environment is measured against: one agent at a time, the way the
/// Python VLN codebases drive the Matterport3D Simulator — every step recomputes the navigable
/// locations of all 36 views, builds the candidate list in a string-keyed map and allocates
/// fresh containers. Same semantics as sim::BatchEnv (its trajectories must match exactly).
#include <string>
#include <vector>

#include "winnav/graph/NavGraph.h"
#include "winnav/sim/BatchEnv.h"

namespace winnav::bench {

class NaiveEnv {
 public:
  NaiveEnv(const graph::NavGraph& graph, const sim::CameraConfig& camera);
  void reset(const sim::Episode& episode);
  /// Candidates at the current state (heading relative to the agent), recomputed per call.
  std::vector<sim::Candidate> candidates() const;
  /// Teacher action (index into candidates(), or kStopAction).
  int32_t teacher(const std::vector<sim::Candidate>& cands) const;
  /// Moves to candidate `index`; kStopAction ends the episode.
  void step(int32_t index, const std::vector<sim::Candidate>& cands);
  bool done() const { return done_; }
  const std::vector<sim::TrajectoryPoint>& trajectory() const { return trajectory_; }

 private:
  const graph::NavGraph& graph_;
  sim::CameraConfig camera_;
  const sim::Episode* episode_ = nullptr;
  sim::ViewState state_;
  bool done_ = true;
  std::vector<sim::TrajectoryPoint> trajectory_;
};

}  // namespace winnav::bench
