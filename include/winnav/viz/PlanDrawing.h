#pragma once
/// Top-down plan drawing of a world::House with an optional navigation overlay, for people:
/// every floor side by side, rooms filled with a colour per room type (planRoomColour,
/// RoomColours.h) and labelled with roomTypeName(), walls as dark lines with gaps at the doors (and
/// a door swing), stairs hatched with an arrow pointing up the flight, furniture as outlined boxes
/// labelled with their category, viewpoints as dots, graph edges as thin lines, a path as a thick
/// polyline with a start (green) and an end (red) marker (over a reference path, light blue), a legend of the room types and a title
/// with the scan. Image frame: north (+y) is up, east (+x) to the right.
#include <array>
#include <cstdint>
#include <filesystem>
#include <utility>
#include <vector>

#include "winnav/world/House.h"

namespace winnav::viz {

/// What to draw on top of the house.
struct PlanOverlay {
  /// Viewpoint positions (x, y, z), metres; the floor of a viewpoint is
  /// floor(z / house.floorHeightM), clamped to the house's floors.
  std::vector<std::array<double, 3>> viewpoints;
  /// Graph edges as pairs of indices into viewpoints. An edge between two floors is drawn on
  /// both, dashed.
  std::vector<std::pair<int32_t, int32_t>> edges;
  /// A path as indices into viewpoints, start first.
  std::vector<int32_t> path;
  /// Another path drawn under `path`, wider and light blue: the reference an agent's `path`
  /// is compared with.
  std::vector<int32_t> referencePath;
};

/// Pixel layout of a plan image. The house extents are the bounding box of all rooms (all
/// floors share it). Floor f occupies the panel starting at x = f·panelWidthPx, below the title.
struct PlanLayout {
  int32_t pixelsPerMetre = 40;
  double minX = 0, minY = 0, maxX = 0, maxY = 0;  ///< house extents, metres
  int32_t marginPx = 30;                          ///< around the plan inside each panel
  int32_t titleHeightPx = 40;
  int32_t legendHeightPx = 0;
  int32_t panelWidthPx = 0;   ///< ceil((maxX − minX)·ppm) + 2·marginPx
  int32_t panelHeightPx = 0;  ///< ceil((maxY − minY)·ppm) + 2·marginPx
  int32_t widthPx = 0;        ///< numFloors · panelWidthPx
  int32_t heightPx = 0;       ///< titleHeightPx + panelHeightPx + legendHeightPx
  /// Pixel position of world point (x, y) on floor `floor`.
  std::array<double, 2> toPixel(int32_t floor, double x, double y) const;
};

/// Layout drawPlan uses for `house`. Throws Error for a house without rooms or
/// pixelsPerMetre outside 4..1000.
PlanLayout planLayout(const world::House& house, int32_t pixelsPerMetre = 40);

/// Draws the plan of `house` with `overlay` into an RGB PNG of size planLayout(house, ppm).
/// Throws Error for overlay indices out of range, the cases of planLayout, or a write failure
/// (naming the file).
void drawPlan(const world::House& house, const PlanOverlay& overlay,
              const std::filesystem::path& pngFile, int32_t pixelsPerMetre = 40);

}  // namespace winnav::viz
