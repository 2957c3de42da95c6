#pragma once
/// The semantic sensor (SPEC section 7a): for every view of every panorama, the room type(s)
/// the view looks into, the mpcat40 object categories it sees and a depth summary, built from
/// the dataset's labels (Matterport3D) or exact floor plans (procedural worlds), with a seeded
/// noise model (noise 0 = oracle).
///
/// Layout of one view's vector (D = semanticDim() = 74 floats):
///   [0, 30)   room part: a distribution (sums to 1, or all 0 when nothing is known) over the
///             30 Matterport3D region codes in the label2index order of vp2room_label.json:
///             a b c d e f g h i j k l m n o p r s t u v w x y z B C D S Z.
///   [30, 72)  object part: one slot per mpcat40 index 0..41 (void ... unlabeled); strength =
///             largest box area w·h / (640·480) among that category's objects visible in the
///             view (REVERIE BBox), clipped to [0, 1]; 0 = not seen.
///   [72, 74)  depth part: depth / maxDepthM in [0, 1], then 1 / (1 + depth) (depth in metres).
///
/// Matterport3D (no houses/<scan>.json): the neighbours a view looks into are the included
/// viewpoints that the current one can see (connectivity `visible`; a viewpoint it cannot see
/// is never used), within maxDepthM (3-D distance d) and inside the horizontal field of view
/// (|relative heading| <= 40°, the simulator's test for a 640x480 camera with 60° VFOV; a
/// neighbour straight above or below is in every view). Room part: the current viewpoint's
/// label with weight kCurrentRoomWeight plus each such neighbour's label with weight 1/(1+d),
/// normalised. Depth: d of the nearest such neighbour, else maxDepthM. The elevation rows
/// (±30°) use the same set as the horizon row of their heading (elevation never filters, as in
/// the simulator), so the three rows differ only in their objects.
///
/// Procedural (houses/<scan>.json present): a horizontal ray from the viewpoint along the
/// view heading crosses rooms, leaves a room only through a door opening and stops at the
/// first wall, at the edge of the house, or at maxDepthM (a door to the outside: the ray goes
/// on, through no more rooms). Room part: each room's type weighted by
/// ∫ exp(−t / kRoomDecayM) dt over the ray's length t inside it, normalised; furniture does
/// not hide rooms (the camera looks over it). Depth: distance to the first wall or to the
/// footprint of the first object that blocks walking, capped at maxDepthM. Rows as above.
///
/// Noise (per view, seeded; noise 0 draws nothing): with probability `noise` the view's
/// dominant room type (largest mass, first on ties), if it belongs to a confusion group
/// {a t} {h e s} {l f n v r} {o i m} {k d D B} {p x y} {j u g}, moves its mass to another
/// member of its group drawn uniformly; each (object, view) sighting is dropped with
/// probability `noise`; with probability noise/2 a spurious object of a category drawn
/// uniformly from 1..40 (not void or unlabeled) with strength uniform in [0.005, 0.05] is
/// added; depth is multiplied by 1 + N(0, (0.3·noise)²) and clipped to [0, maxDepthM]. The
/// stored depth summary is the noisy depth.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "winnav/core/Angles.h"
#include "winnav/core/Fields.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/features/FeatureStore.h"

namespace winnav::features {

// The room part follows the room-type vocabulary (kNumRoomTypes, roomTypeIndex) and the object
// part the mpcat40 one (kNumObjectCategories, mpcat40Index) of core/RoomTypes.h.
constexpr int32_t kNumDepthValues = 2;
constexpr int32_t kSemanticRoomOffset = 0;
constexpr int32_t kSemanticObjectOffset = kSemanticRoomOffset + kNumRoomTypes;
constexpr int32_t kSemanticDepthOffset = kSemanticObjectOffset + kNumObjectCategories;
/// Weight of the current viewpoint's own room in the Matterport3D room part (that of a
/// neighbour at distance 0).
constexpr double kCurrentRoomWeight = 1.0;
/// Decay length of the procedural room part, metres.
constexpr double kRoomDecayM = 3.0;
/// Half of the horizontal field of view used to select neighbours, radians (40°).
constexpr double kSemanticHalfHfovRad = 40.0 * kPi / 180.0;

struct SemanticConfig {
  double noise = 0;       ///< in [0, 1]; 0 = oracle (exactly deterministic, no draws)
  uint64_t seed = 0;      ///< noise stream (one Rng::forItem(seed, scanIndex) per scan)
  double maxDepthM = 10;  ///< sensor range, metres (> 0, finite)
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("noise", "semantic sensor noise (0 = oracle)").flag("--noise").in(0, 1), c.noise);
    visit(Field("seed", "noise seed").flag("--seed"), c.seed);
    visit(Field("maxDepthM", "sensor range, metres").above(0), c.maxDepthM);
  }
  /// Throws Error naming the field and the bad value.
  void validate() const;
};

/// Feature size D of the semantic sensor (74).
int32_t semanticDim();

/// Confusion group (0..6) of a room-part index, or −1 when the type is never confused.
int32_t roomConfusionGroup(int32_t roomIndex);

/// Builds the features of every included viewpoint of every scan in connectivity/scans.txt
/// of the dataset root `root` (keys featureKey(scan, viewpoint), [36, semanticDim()] values
/// and [36] depth summaries in metres). A scan with houses/<scan>.json is procedural, others
/// use regions/vp2room_label.json; objects come from REVERIE/BBox/<scan>_<viewpoint>.json (a
/// missing file: no objects), Matterport3D names mapped through
/// metadata/category_mapping.tsv ('#' read as ' '), procedural ones through the house
/// object's mpcat40 category. progress(done, total) is called once per finished scan, from
/// worker threads but never concurrently. Same (root, config), same store, whatever the
/// thread count. Throws Error naming the file and entry for an invalid config, a missing or
/// malformed file, a viewpoint without a room, or an object whose category cannot be mapped.
std::unique_ptr<InMemoryStore> buildSemanticFeatures(
    const std::filesystem::path& root, const SemanticConfig& config,
    const std::function<void(int32_t, int32_t)>& progress = {});

}  // namespace winnav::features
