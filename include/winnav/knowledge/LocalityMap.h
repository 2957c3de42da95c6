#pragma once
/// Locality Map ground truth (paper III-C, SPEC section 8): for a viewpoint and a heading, an
/// egocentric g×g grid of cells of side s around the agent. The agent stands in the centre
/// cell facing "up": row 0 is the farthest row ahead, column 0 the leftmost. Each cell holds a
/// room-type index (0..29, the Matterport3D region codes in label2index order), kCellNone
/// (wall or outside the house) or kCellUnknown (no information; ignored by losses).
#include <cstdint>
#include <string>
#include <vector>

#include "winnav/world/House.h"

namespace winnav::knowledge {

constexpr int8_t kCellNone = -1;
constexpr int8_t kCellUnknown = -2;

struct LocalityMapConfig {
  int32_t grid = 5;       ///< cells per side, odd (the agent needs a centre cell)
  double cellM = 0.5;     ///< cell side, metres
  /// Labelled graphs (Matterport3D): a cell takes the label of the nearest viewpoint on the
  /// same floor (|dz| < 1.5 m) within this horizontal radius, else kCellUnknown.
  double labelRadiusM = 1.5;
  void validate() const;
};

/// World position (x, y) of the centre of cell (row, col) for an agent at (x, y) with heading
/// `headingRad` (from +y towards +x), snapped to 1 nm so that a centre on a wall falls on the
/// same side whatever the heading.
void cellCentre(const LocalityMapConfig& config, double x, double y, double headingRad, int32_t row,
                int32_t col, double& cx, double& cy);

/// Procedural ground truth from the floor plan: the type of the room containing each cell
/// centre on `floor`, kCellNone outside every room. [grid·grid], row-major.
std::vector<int8_t> localityMapFromPlan(const world::House& house, int32_t floor, double x, double y,
                                        double headingRad, const LocalityMapConfig& config);

/// A labelled viewpoint: position (camera, metres) and room-type index.
struct LabelledPoint {
  double x = 0, y = 0, z = 0;
  int8_t type = kCellUnknown;
};

/// Labelled-graph ground truth: each cell takes the type of the nearest labelled point with
/// |dz| < 1.5 m within config.labelRadiusM of the cell centre, else kCellUnknown.
std::vector<int8_t> localityMapFromLabels(const std::vector<LabelledPoint>& points, double x,
                                          double y, double z, double headingRad,
                                          const LocalityMapConfig& config);

/// Index of a Matterport3D region code in label2index order ("a" → 0, ..., "Z" → 29), or
/// kCellUnknown for an unknown code.
int8_t roomTypeIndex(const std::string& code);

/// The room type an instruction names last ("... and stop in the kitchen" → kitchen), by the
/// region names of world::roomTypeName and common synonyms (hall, bath, foyer, den, ...),
/// case-insensitive, whole words, two-word names before their last word ("dining room" is
/// not "room"). The generic "room" (z) and "junk" (Z) name no type. kCellUnknown when it names
/// none.
int8_t instructedRoomType(const std::string& instruction);

}  // namespace winnav::knowledge
