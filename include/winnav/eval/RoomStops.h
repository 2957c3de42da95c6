#pragma once
/// Where the agents stopped, against the room of each reference path's last viewpoint (its
/// Matterport3D region in vp2room_label.json): a diagnosis of navigation failures beside the
/// official metrics, not one of them. On REVERIE it separates "never reached the room the
/// instruction names" from "reached it and stopped at the wrong viewpoint".
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "winnav/eval/Evaluator.h"
#include "winnav/eval/Submission.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/sim/EpisodeSet.h"

namespace winnav::eval {

struct RoomStopSummary {
  int64_t episodes = 0;    ///< scored: the goal viewpoint and the stop viewpoint both have a region
  int64_t unlabelled = 0;  ///< left out: the goal or the stop viewpoint has no region
  int64_t sameRoom = 0;    ///< stops in the goal's room (same scan, same region index)
  int64_t sameType = 0;    ///< stops in a room of the goal room's type (sameRoom included)
  double successInRoom = 0;     ///< SR (%) of the stops in the goal's room; 0 when there are none
  double successElsewhere = 0;  ///< SR (%) of the other scored stops; 0 when there are none
  /// Rates ×100 under the keys episodes, same_type, same_room, sr_in_room, sr_elsewhere
  /// (same_type and same_room in % of the scored episodes).
  std::vector<std::pair<std::string, double>> summary() const;
};

/// Counts, per episode of `report` (scored by evaluate() from `predictions` on `split`), whether
/// the trajectory's last viewpoint lies in the reference goal's room and in a room of its type.
/// A region index of −1 counts as no region. Throws Error when `report` and `split` differ in
/// length or order, or a prediction is missing (both mean the report is not of this split).
RoomStopSummary summariseRoomStops(const EvalReport& report, const sim::EpisodeSet& split,
                                   const graph::GraphSet& graphs,
                                   const std::vector<Prediction>& predictions,
                                   const io::RoomLabels& labels);

}  // namespace winnav::eval
