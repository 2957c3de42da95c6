#include "winnav/eval/Submission.h"

#include <cmath>
#include <fstream>
#include <unordered_set>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/io/JsonReader.h"

namespace winnav::eval {

std::vector<Prediction> readSubmission(const std::filesystem::path& file) {
  const io::Json doc = io::readJsonFile(file);
  const io::JsonWhere where(file.string());
  io::asArray(doc, where);
  std::vector<Prediction> preds(doc.size());
  for (size_t i = 0; i < doc.size(); ++i) {
    const io::JsonWhere at = where.entry(i);
    Prediction& p = preds[i];
    p.instrId = io::asString(io::requireField(doc[i], "instr_id", at), at.field("instr_id"));
    const io::JsonWhere trajAt = at.field("trajectory");
    const io::Json& traj = io::asArray(io::requireField(doc[i], "trajectory", at), trajAt);
    p.trajectory.reserve(traj.size());
    for (size_t k = 0; k < traj.size(); ++k) {
      const io::Json& point = traj[k];
      // A well-formed point is read directly; any other goes through the checks that name it
      // (building those names for every point took longer than parsing the file).
      if (point.is_array() && point.size() == 3 && point[0].is_string() && point[1].is_number() &&
          point[2].is_number() && std::isfinite(point[1].get<double>()) && std::isfinite(point[2].get<double>())) {
        p.trajectory.push_back({point[0].get<std::string>(), point[1].get<double>(), point[2].get<double>()});
        continue;
      }
      const io::JsonWhere pointAt = trajAt.element(k);
      io::asArray(point, pointAt, 3);
      p.trajectory.push_back({io::asString(point[0], pointAt.element(0)),
                              io::asFiniteNumber(point[1], pointAt.element(1)),
                              io::asFiniteNumber(point[2], pointAt.element(2))});
    }
    if (doc[i].contains("predObjId")) {
      p.predObjId = io::asInt(doc[i]["predObjId"], at.field("predObjId"));
    }
  }
  return preds;
}

void validateSubmission(const std::vector<Prediction>& predictions, const sim::EpisodeSet& split,
                        const graph::GraphSet& graphs, const std::string& label) {
  resolveSubmission(predictions, split, graphs, label);
}

std::vector<std::vector<graph::NodeId>> resolveSubmission(
    const std::vector<Prediction>& predictions, const sim::EpisodeSet& split,
    const graph::GraphSet& graphs, const std::string& label) {
  std::vector<std::vector<graph::NodeId>> nodes(split.size());
  std::vector<uint8_t> covered(split.size(), 0);
  for (size_t i = 0; i < predictions.size(); ++i) {
    const Prediction& p = predictions[i];
    // The message prefix is only built when something is wrong (this loop is the hot path of
    // `winnav eval`).
    auto at = [&] {
      return label + ": entry " + std::to_string(i) + " (instr_id '" + p.instrId + "')";
    };
    const auto index = split.find(p.instrId, i);
    WINNAV_CHECK(index.has_value(), at(), ": instr_id is not in the split");
    WINNAV_CHECK(!covered[*index], at(), ": instr_id appears twice");
    covered[*index] = 1;
    const sim::Episode& ep = split[*index];
    const graph::NavGraph& g = graphs.graph(ep.scanIndex);
    WINNAV_CHECK(!p.trajectory.empty(), at(), ": field 'trajectory' is empty");
    graph::NodeId previous = graph::kInvalidNode;
    std::vector<graph::NodeId>& path = nodes[*index];
    path.reserve(p.trajectory.size());
    for (size_t k = 0; k < p.trajectory.size(); ++k) {
      const std::string& vp = p.trajectory[k].viewpoint;
      // Turning in place repeats the previous viewpoint: no lookup needed then.
      const auto node =
          k > 0 && vp == p.trajectory[k - 1].viewpoint ? std::optional(previous) : g.find(vp);
      WINNAV_CHECK(node.has_value(), at(), ": trajectory[", k, "]: viewpoint '", vp,
                   "' is not an included viewpoint of scan '", g.scan(), "'");
      if (k == 0) {
        WINNAV_CHECK(*node == ep.start, at(), ": trajectory[0]: starts at '", vp,
                     "' but the episode starts at '", g.viewpointId(ep.start), "'");
      } else if (*node != previous) {
        WINNAV_CHECK(g.isEdge(previous, *node), at(), ": trajectory[", k, "]: moves from '",
                     g.viewpointId(previous), "' to '", vp, "' but the navigation graph of scan '",
                     g.scan(), "' has no such edge");
      }
      previous = *node;
      path.push_back(*node);
    }
    if (split.task() == io::Task::kReverie) {
      WINNAV_CHECK(p.predObjId.has_value(), at(), ": field 'predObjId' is missing (REVERIE)");
    }
  }
  for (size_t e = 0; e < split.size(); ++e) {
    if (covered[e]) continue;
    size_t missing = 0;
    for (uint8_t c : covered) missing += c == 0;
    fail(label, ": instruction '", split[e].instrId, "' of the split has no entry (", missing,
         " of ", split.size(), " missing)");
  }
  return nodes;
}

void writeSubmission(const std::filesystem::path& file, const std::vector<Prediction>& predictions,
                     const sim::EpisodeSet& split, const graph::GraphSet& graphs) {
  validateSubmission(predictions, split, graphs, file.string() + " (not written)");
  io::Json doc = io::Json::array();
  for (const Prediction& p : predictions) {
    io::Json traj = io::Json::array();
    for (const auto& point : p.trajectory) {
      traj.push_back({point.viewpoint, point.headingRad, point.elevationRad});
    }
    io::Json entry = {{"instr_id", p.instrId}, {"trajectory", std::move(traj)}};
    if (p.predObjId) entry["predObjId"] = *p.predObjId;
    doc.push_back(std::move(entry));
  }
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  WINNAV_CHECK(std::filesystem::is_directory(folder), file.string(), ": cannot open for writing (no folder ",
               folder.string(), ")");
  writeFileAtomically(file, doc.dump() + '\n');
}

Prediction toPrediction(const sim::Episode& episode, const graph::NavGraph& graph,
                        const std::vector<sim::TrajectoryPoint>& trajectory,
                        std::optional<int64_t> predObjId) {
  Prediction p;
  p.instrId = episode.instrId;
  p.predObjId = predObjId;
  p.trajectory.reserve(trajectory.size());
  for (const auto& point : trajectory) {
    p.trajectory.push_back({graph.viewpointId(point.node), point.headingRad, point.elevationRad});
  }
  return p;
}

std::vector<graph::NodeId> predictedNodes(const Prediction& prediction,
                                          const graph::NavGraph& graph) {
  std::vector<graph::NodeId> nodes;
  nodes.reserve(prediction.trajectory.size());
  for (const auto& point : prediction.trajectory) {
    const auto node = graph.find(point.viewpoint);
    WINNAV_CHECK(node.has_value(), "viewpoint '", point.viewpoint, "' is not in scan '",
                 graph.scan(), "'");
    nodes.push_back(*node);
  }
  return nodes;
}

}  // namespace winnav::eval
