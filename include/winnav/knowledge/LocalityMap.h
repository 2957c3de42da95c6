#pragma once
/// Locality Map ground truth (paper III-C, SPEC section 8): for a viewpoint and a heading, an
/// egocentric g×g grid of cells of side s around the agent (the cell geometry is
/// core/EgoGrid.h). Each cell holds a room-type index (0..29, core/RoomTypes.h),
/// kCellNone (wall or outside the house) or kCellUnknown (no information; ignored by losses).
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "winnav/core/EgoGrid.h"
#include "winnav/core/EnumNames.h"
#include "winnav/core/Fields.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/world/House.h"

namespace winnav::knowledge {

constexpr int8_t kCellNone = -1;
constexpr int8_t kCellUnknown = -2;

/// How a labelled graph (Matterport3D, no floor plan) fills a cell:
///  - nearest: the type of the nearest labelled viewpoint on the same floor within labelRadiusM;
///  - extent: the room whose extent holds the cell (knowledge/RoomExtents.h), where no extent
///    does the nearest rule.
enum class LabelRule { kNearest, kExtent };
inline const NameTable<LabelRule, 2>& names(LabelRule) {
  static constexpr NameTable<LabelRule, 2> kNames{{{LabelRule::kNearest, "nearest"}, {LabelRule::kExtent, "extent"}}};
  return kNames;
}

struct LocalityMapConfig {
  int32_t grid = 5;       ///< cells per side, odd (the agent needs a centre cell)
  double cellM = 0.5;     ///< cell side, metres
  /// Labelled graphs (Matterport3D): a cell takes the label of the nearest viewpoint on the
  /// same floor (|dz| < 1.5 m) within this horizontal radius, else kCellUnknown.
  double labelRadiusM = 1.5;
  LabelRule labels = LabelRule::kNearest;  ///< labelled graphs only
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("grid", "locality map cells per side (odd)").flag("--grid").in(1, 63), c.grid);
    visit(Field("cellM", "locality map cell side, metres").flag("--cell").above(0).atMost(10), c.cellM);
    visit(Field("labelRadiusM", "labelled graphs: radius of a cell's nearest viewpoint, metres").above(0),
          c.labelRadiusM);
    visit(Field("labels", "labelled graphs (Matterport3D): nearest (the nearest labelled viewpoint) or extent (room "
                          "extents from viewpoints and REVERIE objects, then nearest)")
              .flag("--labels")
              .addedLater(),
          c.labels);
  }
  /// Throws Error naming the field for a value out of range or an even grid.
  void validate() const;
  /// The cell geometry of this map.
  EgoGrid egoGrid() const { return EgoGrid{grid, cellM}; }
};

/// EgoGrid::cellCentre of config.egoGrid(); the name is kept for the locality-map tests.
inline void cellCentre(const LocalityMapConfig& config, double x, double y, double headingRad,
                       int32_t row, int32_t col, double& cx, double& cy) {
  config.egoGrid().cellCentre(x, y, headingRad, row, col, cx, cy);
}

/// The ring of cell `cell` (row-major in a grid × grid map, grid odd): its Chebyshev distance
/// in cells from the centre cell, where the agent stands. Rings run 0..grid / 2.
inline int32_t cellRing(int32_t cell, int32_t grid) {
  const int32_t half = grid / 2, dr = cell / grid - half, dc = cell % grid - half;
  return std::max(dr < 0 ? -dr : dr, dc < 0 ? -dc : dc);
}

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

/// The cell value of a region code: its room-type index (winnav::roomTypeIndex, "a" → 0, ...,
/// "Z" → 29), or kCellUnknown (not kNoRoomType) for an unknown code.
int8_t cellOfRoomCode(const std::string& code);

/// The room type an instruction names last ("... and stop in the kitchen" → kitchen), by the
/// region names of roomTypeName (core/RoomTypes.h) and common synonyms (hall, bath, foyer, den, ...),
/// case-insensitive, whole words, two-word names before their last word ("dining room" is
/// not "room"). The generic "room" (z) and "junk" (Z) name no type. kCellUnknown when it names
/// none.
int8_t instructedRoomType(const std::string& instruction);

}  // namespace winnav::knowledge
