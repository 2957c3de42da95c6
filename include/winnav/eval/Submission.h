#pragma once
/// Leaderboard submission files: `[{"instr_id": "<id>_<k>", "trajectory": [[vp, heading,
/// elevation], ...]}]`, REVERIE adding `"predObjId": int`.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "winnav/graph/GraphSet.h"
#include "winnav/io/Episodes.h"
#include "winnav/sim/BatchEnv.h"
#include "winnav/sim/EpisodeSet.h"

namespace winnav::eval {

struct PredictionPoint {
  std::string viewpoint;
  double headingRad = 0;
  double elevationRad = 0;
};

struct Prediction {
  std::string instrId;
  std::vector<PredictionPoint> trajectory;
  std::optional<int64_t> predObjId;
};

/// Reads a submission file; checks its shape only (types, fields). Throws Error naming the
/// file, the entry and the field.
std::vector<Prediction> readSubmission(const std::filesystem::path& file);

/// Checks a submission against a split and names the first bad entry (`label` prefixes every
/// message): unknown or duplicate instr_id, empty trajectory, a first point that is not the
/// episode start, a viewpoint that is not in the scan, a move between distinct viewpoints that
/// is not a graph edge, a missing predObjId (REVERIE), an instruction of the split without an
/// entry.
void validateSubmission(const std::vector<Prediction>& predictions, const sim::EpisodeSet& split,
                        const graph::GraphSet& graphs, const std::string& label);

/// validateSubmission that also returns the node sequence of every instruction, indexed like
/// the split (so scoring does not look the viewpoint ids up again).
std::vector<std::vector<graph::NodeId>> resolveSubmission(
    const std::vector<Prediction>& predictions, const sim::EpisodeSet& split,
    const graph::GraphSet& graphs, const std::string& label);

/// Validates, then writes atomically (temporary file + rename): an invalid submission leaves
/// no file behind and throws.
void writeSubmission(const std::filesystem::path& file, const std::vector<Prediction>& predictions,
                     const sim::EpisodeSet& split, const graph::GraphSet& graphs);

/// The submission entry of an environment trajectory.
Prediction toPrediction(const sim::Episode& episode, const graph::NavGraph& graph,
                        const std::vector<sim::TrajectoryPoint>& trajectory,
                        std::optional<int64_t> predObjId);

/// The node sequence of a (validated) prediction.
std::vector<graph::NodeId> predictedNodes(const Prediction& prediction,
                                          const graph::NavGraph& graph);

}  // namespace winnav::eval
