// House generator, scene graph and house files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "winnav/core/Error.h"
#include "winnav/graph/NavGraph.h"
#include "winnav/world/HouseGenerator.h"
#include "winnav/world/SceneGraph.h"

namespace winnav::world {
namespace {

TEST(HouseGenerator, SameSeedSameHouse) {
  const House a = generateHouse(3, 5), b = generateHouse(3, 5), c = generateHouse(4, 5);
  ASSERT_EQ(a.rooms.size(), b.rooms.size());
  for (size_t i = 0; i < a.rooms.size(); ++i) {
    EXPECT_EQ(a.rooms[i].type, b.rooms[i].type);
    EXPECT_EQ(a.rooms[i].rect.x0, b.rooms[i].rect.x0);
    EXPECT_EQ(a.rooms[i].rect.y1, b.rooms[i].rect.y1);
  }
  EXPECT_EQ(a.objects.size(), b.objects.size());
  EXPECT_EQ(a.scan, "s3h005");
  bool differs = a.rooms.size() != c.rooms.size();
  for (size_t i = 0; !differs && i < a.rooms.size(); ++i) differs = a.rooms[i].rect.x1 != c.rooms[i].rect.x1;
  EXPECT_TRUE(differs);
}

TEST(HouseGenerator, HousesAreValidAndConnected) {
  std::map<std::string, int> types;
  int twoFloors = 0;
  for (int32_t i = 0; i < 40; ++i) {
    const House h = generateHouse(11, i);
    SCOPED_TRACE(h.scan);
    EXPECT_GE(h.rooms.size(), 4u);
    EXPECT_LE(h.rooms.size(), 20u);
    twoFloors += h.numFloors == 2;
    // Rooms of one floor do not overlap.
    for (const Room& a : h.rooms) {
      ++types[a.type];
      EXPECT_NE(a.type, "?");
      for (const Room& b : h.rooms) {
        if (a.id >= b.id || a.floor != b.floor) continue;
        const bool overlap = a.rect.x0 < b.rect.x1 - 1e-9 && b.rect.x0 < a.rect.x1 - 1e-9 &&
                             a.rect.y0 < b.rect.y1 - 1e-9 && b.rect.y0 < a.rect.y1 - 1e-9;
        EXPECT_FALSE(overlap) << a.id << " " << b.id;
      }
    }
    const Scene scene = buildScene(h);
    EXPECT_TRUE(scene.connected);
    EXPECT_TRUE(scene.roomsWithoutViewpoint.empty());
    for (const SceneViewpoint& v : scene.viewpoints) {
      EXPECT_EQ(h.roomAt(v.x, v.y, v.floor), v.room);
      for (const Object& o : h.objects) {
        if (o.room == v.room && o.blocksWalking) EXPECT_FALSE(o.footprint.contains(v.x, v.y));
      }
    }
  }
  EXPECT_GT(twoFloors, 0);
  EXPECT_GT(types["b"], 0);
  EXPECT_GT(types["k"], 0);
  EXPECT_GT(types["h"], 0);
}

}  // namespace
}  // namespace winnav::world
