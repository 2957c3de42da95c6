#pragma once
// Internal to winnav_train: the adapter from the simulator's observation buffers (and, for the
// WIN agents, the egocentric locality maps) to one decision's models::NavStepInput. Every
// position is metres from the episode's start in world axes; every angle is relative to the
// agent's heading (history tokens: to the start heading).
//
// Tokens of the observation stream, per item: slot 0 = stop (the agent's position, no view
// feature), slots 1..cmax = the navigable candidates, then the 36 views (those a candidate is
// attached to left empty).
#include <torch/torch.h>

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "AgentContext.h"
#include "MapClasses.h"
#include "winnav/core/EgoGrid.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/graph/NavGraph.h"
#include "winnav/models/NavAgent.h"
#include "winnav/sim/BatchEnv.h"
#include "winnav/sim/ObjectIndex.h"

namespace winnav::train::detail {

/// What the adapter needs of one item beyond the observation.
struct ItemFrame {
  const graph::NavGraph* graph = nullptr;
  graph::Vec3 start{};         ///< the episode's start: origin of positions and of the scene grid
  double startHeadingRad = 0;  ///< origin of the history tokens' headings
  int32_t scanIndex = 0;       ///< of graph in its GraphSet (REVERIE's objects)
};

/// The observation stream of one decision: in.obsFeat [B, O, D], obsAngle [B, O, 4] (cos/sin
/// of relative heading and elevation), obsType, obsPos [B, O, 3], obsMask, obsAction with
/// O = 1 + cmax + 36; inactive items stay all zero and masked. On the CPU.
void fillObservationTokens(models::NavStepInput& in, const sim::BatchObservation& obs,
                           const std::vector<ItemFrame>& frames, const features::FeatureStore& store, int64_t cmax);

/// REVERIE's object tokens of one decision: for each active item the objects seen from its
/// viewpoint, the largest boxes first (the earlier in the BBox file on ties), at most
/// `maxObjects`: in.objFeat [B, K, F] (category one-hot, box area, width and height as
/// fractions of the 640x480 view, share of the 36 views seeing it), in.objAngle [B, K, 4]
/// (heading and elevation of the box centre, relative to the agent; the camera's 60° vertical
/// field of view), in.objName [B, K, kObjectNamePieces] and in.objMask [B, K], K the most
/// objects of any item (0 when none sees any). The last two features say how much of the
/// object's name and of its category's name (word pieces) item b's instruction `instructions[b]`
/// holds: REVERIE instructions name their object. objIds[b] gets item b's objIds in token
/// order. On the CPU.
void fillObjectTokens(models::NavStepInput& in, const sim::BatchObservation& obs, const std::vector<ItemFrame>& frames,
                      const sim::ObjectIndex& objects,
                      const std::vector<std::unordered_map<int64_t, ObjectWords>>& words, int32_t maxObjects,
                      const std::vector<const std::vector<int64_t>*>& instructions,
                      std::vector<std::vector<int64_t>>& objIds);

/// Greedy REVERIE decoding that searches on: where none of item b's object tokens (in.objFeat
/// and in.objMask of fillObjectTokens) has at least `minShare` of its name's or of its
/// category's word pieces in the instruction, the stop slot of in.obsAction is cleared, so the
/// agent moves on (until the environment's action limit ends the episode). An item with no
/// other possible observation slot keeps its stop. On the CPU; returns the items gated.
int64_t maskStopsWithoutMention(models::NavStepInput& in, float minShare = 0.5f);

/// The 60° sectors of an egocentric map: for a direction (bearing from the agent's heading),
/// the mean class distribution of the cells whose centres lie within 30° of it (the agent's
/// own cell excluded), and the mean probability of one room type there.
class EgoSectors {
 public:
  explicit EgoSectors(const EgoGrid& grid);
  /// `ego` is one map [g·g, kMapClasses]. Adds the sector's mean distribution into dst[0..C)
  /// (dst must start at zero) and, when roomType >= 0, sets `prior` to the mean probability of
  /// roomType there. Where no cell lies in the sector, dst and prior are left as they are.
  void average(const float* ego, double relHeadingRad, int32_t roomType, float* dst, float& prior) const;

 private:
  std::vector<double> bearingRad_, rangeM_;
};

/// WIN's per-slot room features: in.viewRoom [B, O, C + 4] — the stop slot: the agent's own
/// cell's distribution and the instructed room's probability there; a candidate: its sector's
/// distribution, the instructed room's probability there, cos/sin of its relative heading and
/// its distance / 3 m — and the returned room prior [B, O] (the instructed room's probability
/// per slot; 1 where the instruction names no room or the slot is no action). `ego` is
/// [B, g·g, C] on the CPU, contiguous.
torch::Tensor fillViewRooms(torch::Tensor& viewRoom, const sim::BatchObservation& obs,
                            const std::vector<ItemFrame>& frames, const torch::Tensor& ego, const EgoSectors& sectors,
                            int64_t cmax, const std::vector<int32_t>& instructedRoom);

/// One item's history of decisions (STP): the node of each history token and whether the
/// item was active at that decision.
struct ItemHistory {
  std::vector<graph::NodeId> nodes;
  std::vector<uint8_t> valid;
};

/// TD-STP's history stream after `histories` got this decision's entry: in.histFeat [B, D]
/// (the mean of the 36 view features), histAngle [B, 4], histPos [B, 3], step [B], and the
/// masks histValid [B, t+1], histAdjacency [B, t+1, t+1] (same node or a graph edge) and
/// histAction [B, t+1] (a valid token at another node can be jumped back to). On the CPU.
void fillHistoryTokens(models::NavStepInput& in, const sim::BatchObservation& obs, const std::vector<ItemFrame>& frames,
                       const std::vector<ItemHistory>& histories, const features::FeatureStore& store, int32_t t);

/// WIN + STP's scene map: each decision's egocentric map moved onto the scene grid by the
/// agent's pose (cell centres rotated by the heading, translated by the position, relative to
/// the start), summed per scene cell over the episode.
class SceneMapAccumulator {
 public:
  SceneMapAccumulator(int32_t batch, const EgoGrid& ego, const SceneGrid& scene);
  /// Adds item b's map `ego` ([g·g, C]) seen at `here` with heading `headingRad`; cells with
  /// no probability mass (unknown ground truth) add nothing.
  void add(int32_t b, const graph::Vec3& here, double headingRad, const graph::Vec3& start, const float* ego);
  /// [B, G², C + 2]: per scene cell the mean distribution of what landed there, the
  /// instructed room's probability (0 where none is named) and log(1 + count); zero where
  /// nothing landed.
  torch::Tensor map(const std::vector<int32_t>& instructedRoom) const;

 private:
  EgoGrid ego_;
  SceneGrid scene_;
  std::vector<std::vector<float>> sum_, count_;  // [B][G²·C], [B][G²]
};

}  // namespace winnav::train::detail
