#pragma once
/// From a house to what a navigation dataset holds: viewpoints, the Matterport3D-format
/// connectivity (unobstructed = a straight walk of at most 5 m through free space and door
/// openings; visible = line of sight through walls' openings), room labels and the objects each
/// viewpoint sees per view (REVERIE BBox).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "winnav/core/Fields.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/world/House.h"

namespace winnav::world {

/// One panorama location. z is the camera position (floor + cameraHeightM).
struct SceneViewpoint {
  std::string id;  ///< 32 hex digits, deterministic from the scan and the index
  double x = 0, y = 0, z = 0;
  int32_t room = -1;
  int32_t floor = 0;
};

struct SceneConfig {
  double spacingM = 2.0;           ///< grid spacing of viewpoints inside a room
  double maxEdgeM = 5.0;           ///< longest unobstructed edge (horizontal)
  double furnitureClearanceM = 0.3;
  double doorClearanceM = 0.15;    ///< a walk through a door keeps this far from its jambs
  double objectRangeM = 4.0;       ///< objects further away are not annotated (REVERIE: ~3 m)
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("spacingM", "grid spacing of viewpoints inside a room, metres").above(0), c.spacingM);
    visit(Field("maxEdgeM", "longest unobstructed edge, metres").above(0), c.maxEdgeM);
    visit(Field("furnitureClearanceM", "clearance of a walk from furniture, metres").atLeast(0),
          c.furnitureClearanceM);
    visit(Field("doorClearanceM", "clearance of a walk through a door from its jambs, metres").atLeast(0),
          c.doorClearanceM);
    visit(Field("objectRangeM", "objects further away are not annotated, metres").above(0), c.objectRangeM);
  }
  /// Throws Error naming the field for a value out of range.
  void validate() const;
};

struct Scene {
  std::vector<SceneViewpoint> viewpoints;
  io::ScanConnectivity connectivity;  ///< all viewpoints included
  /// True when every viewpoint can reach every other one over unobstructed edges.
  bool connected = false;
  /// Rooms without a viewpoint (a generated house with any is redrawn).
  std::vector<int32_t> roomsWithoutViewpoint;
};

/// Places viewpoints (about spacingM apart, at least one per room where it fits, one on each
/// side of every inner door, one at the foot and one at the top of every flight of stairs) and
/// builds the connectivity.
Scene buildScene(const House& house, const SceneConfig& config = {});

/// Whether a person can walk (checkFurniture) or see straight from (ax, ay) to (bx, by) on
/// `floor`: the segment stays inside rooms, crosses walls only through door openings (at least
/// doorClearanceM from the jambs when walking) and, when walking, keeps clear of furniture.
bool segmentClear(const House& house, int32_t floor, double ax, double ay, double bx, double by,
                  bool checkFurniture, const SceneConfig& config = {});

/// Objects seen from a viewpoint, with the 36-view visibility and 2-D boxes of a 640×480
/// Matterport3D camera (REVERIE BBox layout).
std::vector<io::BBoxObject> objectsSeenFrom(const House& house, const SceneViewpoint& vp,
                                            const SceneConfig& config = {});

}  // namespace winnav::world
