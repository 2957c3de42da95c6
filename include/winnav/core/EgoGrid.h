#pragma once
/// The two grids of the Locality Map and the WIN agent, written once.
///
/// EgoGrid: the egocentric g×g map (paper III-C). The agent stands in the centre cell facing
/// "up": row 0 is the farthest row ahead, column 0 the leftmost; cells are `cellM` metres.
///
/// SceneGrid: TD-STP's allocentric G×G scene grid, cells `spacingM` apart, centred on the
/// episode's start; cell k = i·G + j with i along world x and j along world y.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace winnav {

struct EgoGrid {
  int32_t grid = 5;    ///< cells per side, odd
  double cellM = 0.5;  ///< cell side, metres

  int32_t cells() const { return grid * grid; }
  int32_t centre() const { return grid / 2; }
  /// Metres ahead of the agent of row `row` (negative behind).
  double aheadM(int32_t row) const { return (centre() - row) * cellM; }
  /// Metres to the right of the agent of column `col` (negative left).
  double rightM(int32_t col) const { return (col - centre()) * cellM; }
  /// Bearing of cell (row, col) from the agent, radians from ahead towards the right.
  double bearingRad(int32_t row, int32_t col) const { return std::atan2(rightM(col), aheadM(row)); }
  /// Distance of cell (row, col)'s centre from the agent, metres.
  double rangeM(int32_t row, int32_t col) const { return std::hypot(aheadM(row), rightM(col)); }

  /// World position (x, y) of the centre of cell (row, col) for an agent at (x, y) with
  /// heading `headingRad` (from +y towards +x), snapped to 1 nm so that a centre on a wall
  /// falls on the same side whatever the heading.
  void cellCentre(double x, double y, double headingRad, int32_t row, int32_t col, double& cx,
                  double& cy) const {
    const double forward = aheadM(row), right = rightM(col);
    const double sh = std::sin(headingRad), ch = std::cos(headingRad);
    // forward = (sin h, cos h); right = (cos h, −sin h) in the Matterport3D frame.
    cx = x + forward * sh + right * ch;
    cy = y + forward * ch - right * sh;
    // Snap to a nanometre grid: a cell centre that falls on a wall must land on the same side
    // for every heading (sin/cos round differently), or rotated maps would disagree there.
    cx = std::round(cx * 1e9) / 1e9;
    cy = std::round(cy * 1e9) / 1e9;
  }
};

struct SceneGrid {
  int64_t grid = 5;       ///< G, odd
  double spacingM = 6.0;  ///< metres between cell centres

  int64_t cells() const { return grid * grid; }
  /// Distance from the centre to the outermost cell centres, metres.
  double radiusM() const { return static_cast<double>(grid - 1) / 2.0 * spacingM; }
  /// Offset from the start of the centre of cell index i along x (or j along y), metres.
  double offsetM(int64_t i) const { return -radiusM() + static_cast<double>(i) * spacingM; }
  /// The cell nearest the offset (dx, dy) from the start, clamped to the grid.
  int32_t cellOf(double dx, double dy) const {
    const double r = radiusM();
    const auto index = [&](double v) {
      return static_cast<int32_t>(std::clamp<int64_t>(std::llround((v + r) / spacingM), 0, grid - 1));
    };
    return index(dx) * static_cast<int32_t>(grid) + index(dy);
  }
};

}  // namespace winnav
