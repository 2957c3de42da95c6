#pragma once
// Hand-built houses shared by the renderer and knowledge tests, and small generated worlds.
#include <array>
#include <cstdint>
#include <string>

#include <filesystem>

#include "winnav/world/House.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::test {

/// A generated world of `houses` houses with few episodes (fast to write), at `root`.
inline void generateSmallWorld(const std::filesystem::path& root, int32_t houses, uint64_t seed) {
  world::WorldConfig c = world::WorldConfig::forHouses(houses, seed);
  c.r2rPathsPerHouse = 2;
  c.reveriePerHouse = 1;
  world::generateWorld(root, c);
}

/// An axis-aligned object standing on floor 0 of `room`.
inline world::Object fixtureBox(int64_t id, const std::string& category, int32_t room,
                                world::Rect footprint, double z0, double z1, world::Material material,
                                std::array<uint8_t, 3> colour, bool blocks = true) {
  world::Object o;
  o.objId = id;
  o.category = category;
  o.name = category;
  o.room = room;
  o.floor = 0;
  o.footprint = footprint;
  o.z0 = z0;
  o.z1 = z1;
  o.material = material;
  o.colour = colour;
  o.blocksWalking = blocks;
  return o;
}

/// Two furnished rooms side by side on one floor: bedroom [0,5]×[0,6] and living room
/// [5,9]×[0,6]; door 0 between them on x = 5 for y in [2.5, 3.5], door 1 to the outside in the
/// living room's south wall (x in [6.5, 7.5]); objects 1..9.
inline world::House twoRoomHouse(const std::string& scan) {
  using world::Material;
  world::House h;
  h.scan = scan;
  h.numFloors = 1;
  world::Room a;
  a.id = 0;
  a.type = "b";
  a.rect = {0, 0, 5, 6};
  a.floorMaterial = Material::kWood;
  a.wallMaterial = Material::kPaint;
  a.wallColour = {214, 196, 168};
  a.floorColour = {160, 118, 80};
  world::Room b;
  b.id = 1;
  b.type = "l";
  b.rect = {5, 0, 9, 6};
  b.floorMaterial = Material::kTile;
  b.wallMaterial = Material::kStone;
  b.wallColour = {176, 190, 205};
  b.floorColour = {200, 196, 186};
  h.rooms = {a, b};
  world::Door inner;
  inner.id = 0;
  inner.roomA = 0;
  inner.roomB = 1;
  inner.x0 = inner.x1 = 5;
  inner.y0 = 2.5;
  inner.y1 = 3.5;
  world::Door outside;
  outside.id = 1;
  outside.roomA = 1;
  outside.roomB = -1;
  outside.x0 = 6.5;
  outside.x1 = 7.5;
  outside.y0 = outside.y1 = 0;
  h.doors = {inner, outside};
  h.objects = {
      fixtureBox(1, "bed", 0, {0.3, 4.0, 2.3, 5.9}, 0, 0.6, Material::kFabric, {190, 60, 60}),
      fixtureBox(2, "table", 0, {3.5, 0.5, 4.5, 1.5}, 0, 0.75, Material::kWood, {140, 100, 60}),
      fixtureBox(3, "cabinet", 0, {4.3, 4.2, 4.95, 5.9}, 0, 2.0, Material::kWood, {110, 80, 50}),
      fixtureBox(4, "plant", 0, {0.2, 0.2, 0.6, 0.6}, 0, 1.0, Material::kPlant, {60, 140, 50}),
      fixtureBox(5, "picture", 0, {0.0, 1.0, 0.04, 2.2}, 1.2, 1.8, Material::kScreen, {120, 90, 60},
                 false),
      fixtureBox(6, "chest_of_drawers", 0, {2.6, 5.45, 3.8, 5.95}, 0, 0.9, Material::kMetal,
                 {150, 150, 160}),
      fixtureBox(7, "sofa", 1, {8.0, 1.5, 8.95, 4.5}, 0, 0.8, Material::kFabric, {60, 90, 160}),
      fixtureBox(8, "tv", 1, {6.5, 5.95, 7.7, 6.0}, 1.0, 1.7, Material::kScreen, {30, 30, 30}, false),
      fixtureBox(9, "table", 1, {6.2, 2.2, 7.2, 3.0}, 0, 0.45, Material::kCeramic, {230, 230, 225}),
  };
  return h;
}

}  // namespace winnav::test
