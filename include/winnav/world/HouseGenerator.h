#pragma once
/// Procedural floor plans: deterministic from (seed, house index).
///
/// Each floor is a hallway spine with a row of rooms on either side (rooms 2.6–5 m wide,
/// 3.2–5 m deep); some rooms have a small inner room behind them (en-suite bathroom, walk-in
/// closet); the hallway may be split into two hallway rooms; a large room may close one end.
/// Houses with two floors get a stair room on both floors at the same place. Room types are
/// drawn from the Matterport3D calibration (type frequencies, and for doors between
/// neighbouring rooms and for inner rooms, the adjacency counts), with per-floor preferences
/// (kitchen, dining and living rooms downstairs, bedrooms upstairs). Every room gets a door to
/// the hallway or to its parent room; the entryway or living room gets the front door.
/// Furniture and objects are placed per room type with mpcat40 categories.
#include <cstdint>

#include "winnav/core/Fields.h"
#include "winnav/world/Calibration.h"
#include "winnav/world/House.h"

namespace winnav::world {

struct GeneratorConfig {
  int32_t minRooms = 4;
  int32_t maxRooms = 20;
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("minRooms", "fewest rooms of a house").in(4, 40), c.minRooms);
    visit(Field("maxRooms", "most rooms of a house").in(4, 40), c.maxRooms);
  }
  /// Throws Error naming the field for a count outside 4..40 or minRooms above maxRooms.
  void validate() const;
};

/// Scan id of house `index` of a world generated with `seed` ("s<seed>h<index:03>").
std::string houseScanId(uint64_t seed, int32_t index);

/// Generates house `index` of the world seeded `seed`; `attempt` draws another house for the
/// same slot (used when a draw fails a check). Same arguments, same house.
House generateHouse(uint64_t seed, int32_t index, int32_t attempt = 0,
                    const GeneratorConfig& config = {},
                    const RoomStatistics& calibration = matterportCalibration());

}  // namespace winnav::world
