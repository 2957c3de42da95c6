#include "winnav/eval/Evaluator.h"

#include "winnav/core/Error.h"

namespace winnav::eval {

std::vector<std::pair<std::string, double>> EvalReport::values(io::Task task,
                                                               const EpisodeResult& r) {
  if (task == io::Task::kR2R) {
    const R2RScores& s = r.r2r;
    return {{"tl", s.tlM},           {"ne", s.neM},
            {"sr", 100 * s.success}, {"osr", 100 * s.oracleSuccess},
            {"spl", 100 * s.spl},    {"ndtw", 100 * s.ndtw},
            {"sdtw", 100 * s.sdtw},  {"cls", 100 * s.cls}};
  }
  const ReverieScores& s = r.reverie;
  return {{"sr", 100 * s.success}, {"osr", 100 * s.oracleSuccess}, {"spl", 100 * s.spl},
          {"rgs", 100 * s.rgs},    {"rgspl", 100 * s.rgspl},       {"tl", s.tlM}};
}

std::vector<std::pair<std::string, double>> EvalReport::summary() const {
  std::vector<std::pair<std::string, double>> means;
  for (const EpisodeResult& r : episodes) {
    const auto v = values(task, r);
    if (means.empty()) {
      means = v;
    } else {
      for (size_t k = 0; k < v.size(); ++k) means[k].second += v[k].second;
    }
  }
  for (auto& [key, value] : means) value /= static_cast<double>(episodes.size());
  return means;
}

EvalReport evaluate(const sim::EpisodeSet& split, const graph::GraphSet& graphs,
                    const std::vector<Prediction>& predictions, const sim::ObjectIndex* objects,
                    const std::string& label) {
  const auto nodes = resolveSubmission(predictions, split, graphs, label);
  WINNAV_CHECK(split.size() > 0, label, ": the split has no episodes");
  WINNAV_CHECK(split.task() == io::Task::kR2R || objects != nullptr, label,
               ": REVERIE scoring needs the BBox object index");
  for (size_t i = 0; i < split.size(); ++i) {
    const sim::Episode& ep = split[i];
    WINNAV_CHECK(ep.hasReference(), label, ": instruction '", ep.instrId,
                 "' has no reference path (a test split?) and cannot be scored");
    if (split.task() != io::Task::kReverie) continue;
    WINNAV_CHECK(ep.objId.has_value(), label, ": instruction '", ep.instrId,
                 "' has no goal objId in the split file");
    WINNAV_CHECK(!objects->goalNodes(ep.scanIndex, *ep.objId).empty(), label, ": instruction '",
                 ep.instrId, "': goal object ", *ep.objId,
                 " is visible from no viewpoint of its scan (REVERIE/BBox files)");
  }
  EvalReport report;
  report.task = split.task();
  report.episodes.resize(split.size());
  std::vector<int64_t> predObj(split.size(), -1);
  for (size_t i = 0; i < predictions.size(); ++i) {
    predObj[*split.find(predictions[i].instrId, i)] = predictions[i].predObjId.value_or(-1);
  }
  for (size_t index = 0; index < split.size(); ++index) {
    const sim::Episode& ep = split[index];
    const graph::NavGraph& g = graphs.graph(ep.scanIndex);
    EpisodeResult& r = report.episodes[index];
    r.instrId = ep.instrId;
    if (split.task() == io::Task::kR2R) {
      r.r2r = scoreR2R(g, nodes[index], ep.path);
    } else {
      const int64_t goal = *ep.objId;
      r.reverie = scoreReverie(g, nodes[index], ep.path, objects->goalNodes(ep.scanIndex, goal),
                               predObj[index], goal);
    }
  }
  return report;
}

}  // namespace winnav::eval
