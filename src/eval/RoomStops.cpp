#include "winnav/eval/RoomStops.h"

#include <unordered_map>

#include "winnav/core/Error.h"

namespace winnav::eval {

std::vector<std::pair<std::string, double>> RoomStopSummary::summary() const {
  const double n = episodes > 0 ? static_cast<double>(episodes) : 1.0;
  return {{"episodes", static_cast<double>(episodes)},
          {"same_type", 100.0 * static_cast<double>(sameType) / n},
          {"same_room", 100.0 * static_cast<double>(sameRoom) / n},
          {"sr_in_room", successInRoom},
          {"sr_elsewhere", successElsewhere}};
}

RoomStopSummary summariseRoomStops(const EvalReport& report, const sim::EpisodeSet& split,
                                   const graph::GraphSet& graphs,
                                   const std::vector<Prediction>& predictions,
                                   const io::RoomLabels& labels) {
  WINNAV_CHECK(report.episodes.size() == split.size(), "room stops: the report has ",
               report.episodes.size(), " episodes, the split ", split.size());
  std::unordered_map<std::string, const Prediction*> byId;
  for (const Prediction& p : predictions) byId.emplace(p.instrId, &p);
  RoomStopSummary out;
  double successIn = 0, successOut = 0;
  for (size_t i = 0; i < split.size(); ++i) {
    const sim::Episode& e = split.episodes()[i];
    const EpisodeResult& r = report.episodes[i];
    WINNAV_CHECK(r.instrId == e.instrId, "room stops: report episode ", i, " is '", r.instrId,
                 "', the split's is '", e.instrId, "'");
    const auto p = byId.find(e.instrId);
    WINNAV_CHECK(p != byId.end() && !p->second->trajectory.empty(), "room stops: no trajectory for '",
                 e.instrId, "'");
    const graph::NavGraph& g = graphs.graph(e.scanIndex);
    const io::RoomLabel* goal = labels.find(g.scan(), g.viewpointId(e.goal));
    const io::RoomLabel* stop = labels.find(g.scan(), p->second->trajectory.back().viewpoint);
    if (goal == nullptr || stop == nullptr || goal->regionIndex < 0 || stop->regionIndex < 0) {
      ++out.unlabelled;
      continue;
    }
    ++out.episodes;
    const bool sameRoom = goal->regionIndex == stop->regionIndex;
    out.sameType += goal->code == stop->code ? 1 : 0;
    const double success = report.task == io::Task::kReverie ? r.reverie.success : r.r2r.success;
    if (sameRoom) {
      ++out.sameRoom;
      successIn += success;
    } else {
      successOut += success;
    }
  }
  const int64_t elsewhere = out.episodes - out.sameRoom;
  out.successInRoom = out.sameRoom > 0 ? 100.0 * successIn / static_cast<double>(out.sameRoom) : 0.0;
  out.successElsewhere = elsewhere > 0 ? 100.0 * successOut / static_cast<double>(elsewhere) : 0.0;
  return out;
}

}  // namespace winnav::eval
