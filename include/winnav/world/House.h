#pragma once
/// Geometry of a procedural house: axis-aligned rectangular rooms tiling each floor, door
/// openings in the walls between them, stairs between floors and furniture boxes. Frame as in
/// Matterport3D: metres, z up; floor f has its floor at z = f·floorHeightM. Walls are the room
/// rectangles' edges (zero thickness); a wall is open only where a door opening lies on it.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "winnav/core/RoomTypes.h"

namespace winnav::world {

/// An axis-aligned rectangle, x0 < x1, y0 < y1, metres.
struct Rect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double width() const { return x1 - x0; }
  double depth() const { return y1 - y0; }
  double centerX() const { return 0.5 * (x0 + x1); }
  double centerY() const { return 0.5 * (y0 + y1); }
  double area() const { return width() * depth(); }
  bool contains(double x, double y, double margin = 0) const {
    return x >= x0 + margin && x <= x1 - margin && y >= y0 + margin && y <= y1 - margin;
  }
};

/// Surface materials; the renderer gives each a procedural texture.
enum class Material : uint8_t {
  kPaint, kTile, kWood, kCarpet, kStone, kFabric, kMetal, kCeramic, kPlant, kScreen, kGlass,
  kCount
};

/// A room: one region instance with a Matterport3D region code ("b" bedroom, "h" hallway...).
struct Room {
  int32_t id = 0;       ///< index in House::rooms, also the region_index of its viewpoints
  std::string type;     ///< region code, see roomTypeName()
  int32_t floor = 0;
  Rect rect;
  Material floorMaterial = Material::kWood;
  Material wallMaterial = Material::kPaint;
  std::array<uint8_t, 3> wallColour{200, 200, 200};  ///< RGB
  std::array<uint8_t, 3> floorColour{150, 120, 90};
};

/// An opening in the wall between two rooms (or a room and the outside: roomB = −1), on the
/// same floor. The opening is the segment (x0, y0)–(x1, y1), which lies on a shared wall
/// (horizontal: y0 == y1, or vertical: x0 == x1), from the floor up to heightM.
struct Door {
  int32_t id = 0;
  int32_t roomA = -1, roomB = -1;
  int32_t floor = 0;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double heightM = 2.1;
  bool vertical() const { return x0 == x1; }
  double widthM() const { return vertical() ? y1 - y0 : x1 - x0; }
  double centerX() const { return 0.5 * (x0 + x1); }
  double centerY() const { return 0.5 * (y0 + y1); }
};

/// A piece of furniture or an object: an axis-aligned box standing in one room.
struct Object {
  int64_t objId = 0;          ///< unique in the house (REVERIE objId)
  std::string category;       ///< mpcat40 name ("bed", "toilet", "sink", ...)
  std::string name;           ///< raw name as in REVERIE BBox files ("bed", "kitchen#table")
  int32_t room = -1;
  int32_t floor = 0;
  Rect footprint;
  double z0 = 0, z1 = 0;      ///< bottom and top above the room's floor, metres
  Material material = Material::kWood;
  std::array<uint8_t, 3> colour{120, 90, 60};
  bool blocksWalking = true;  ///< false for things on walls (picture, window, tv on wall)
};

/// Stairs joining two stair rooms on consecutive floors with the same rectangle.
struct Stairs {
  int32_t lowerRoom = -1, upperRoom = -1;
  Rect rect;           ///< footprint of the flight inside the stair rooms
  bool ascendsAlongX = true;  ///< rising towards +x (else towards +y)
};

struct House {
  std::string scan;          ///< scan id, e.g. "proc0000"
  int32_t numFloors = 1;
  double floorHeightM = 3.0;   ///< floor-to-floor
  double ceilingHeightM = 2.7; ///< above each floor
  double cameraHeightM = 1.5;  ///< viewpoint height above the floor
  std::vector<Room> rooms;
  std::vector<Door> doors;
  std::vector<Object> objects;
  std::vector<Stairs> stairs;

  /// The room containing (x, y) on `floor`, or −1 (outside). Points on a shared wall belong
  /// to the room with the lower id.
  int32_t roomAt(double x, double y, int32_t floor) const;
  double floorZ(int32_t floor) const { return floor * floorHeightM; }
};

/// houses/<scan>.json ⇄ House. Reading validates (room ids, door rooms and geometry, object
/// rooms) and throws Error naming file, entry and field.
void writeHouse(const House& house, const std::filesystem::path& file);
House readHouse(const std::filesystem::path& file);

}  // namespace winnav::world
