// Locality Map ground truth: cell geometry, agreement with the floor plan, rotation by 90°,
// and the labelled-graph rules (nearest viewpoint on the same floor within a radius; room
// extents from the hulls of a room's viewpoints and objects).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "../world/HouseFixtures.h"
#include "winnav/core/Angles.h"
#include "winnav/core/Error.h"
#include "winnav/knowledge/LocalityMap.h"
#include "winnav/knowledge/RoomExtents.h"
#include "winnav/world/HouseGenerator.h"
#include "winnav/world/SceneGraph.h"

namespace winnav::knowledge {
namespace {

// Hallway (y 0..2) below a bedroom (y 2..6), both x 0..4.
world::House twoRooms() {
  world::House h;
  h.scan = "two";
  world::Room hall;
  hall.id = 0;
  hall.type = "h";
  hall.rect = {0, 0, 4, 2};
  world::Room bed = hall;
  bed.id = 1;
  bed.type = "b";
  bed.rect = {0, 2, 4, 6};
  h.rooms = {hall, bed};
  return h;
}

std::vector<int8_t> rotateClockwise(const std::vector<int8_t>& m, int32_t g) {
  // Turning the agent right by 90° turns the world left in its frame: the cell that was on
  // the right (row r, col c) is now ahead.
  std::vector<int8_t> out(m.size());
  for (int32_t r = 0; r < g; ++r) {
    for (int32_t c = 0; c < g; ++c) out[static_cast<size_t>(g - 1 - c) * g + r] = m[static_cast<size_t>(r) * g + c];
  }
  return out;
}

TEST(LocalityMap, CellCentresFollowTheHeading) {
  LocalityMapConfig cfg;  // 5 × 0.5 m
  double x = 0, y = 0;
  cellCentre(cfg, 1, 1, 0.0, 0, 2, x, y);  // two cells straight ahead, facing +y
  EXPECT_NEAR(x, 1.0, 1e-12);
  EXPECT_NEAR(y, 2.0, 1e-12);
  cellCentre(cfg, 1, 1, kPi / 2, 2, 4, x, y);  // two cells to the right, facing +x
  EXPECT_NEAR(x, 1.0, 1e-12);
  EXPECT_NEAR(y, 0.0, 1e-12);
}

TEST(LocalityMap, PlanMapShowsTheRoomAheadAndOutside) {
  const world::House h = twoRooms();
  LocalityMapConfig cfg;
  // In the hallway at (2, 1.6), facing the bedroom (+y): rows 0-1 (y = 2.6 and 2.1) lie in
  // the bedroom, the rest in the hallway.
  const auto m = localityMapFromPlan(h, 0, 2.0, 1.6, 0.0, cfg);
  const int8_t b = roomTypeIndex("b"), hh = roomTypeIndex("h");
  for (int32_t c = 0; c < 5; ++c) {
    EXPECT_EQ(m[0 * 5 + c], b);
    EXPECT_EQ(m[1 * 5 + c], b);
    EXPECT_EQ(m[2 * 5 + c], hh);
  }
  // Near the left outer wall facing +y, the leftmost column is outside the house.
  const auto edge = localityMapFromPlan(h, 0, 0.3, 1.0, 0.0, cfg);
  for (int32_t r = 0; r < 5; ++r) {
    EXPECT_EQ(edge[static_cast<size_t>(r) * 5 + 0], kCellNone);
    EXPECT_NE(edge[static_cast<size_t>(r) * 5 + 2], kCellNone);
  }
}

TEST(LocalityMap, RotatingTheHeadingRotatesTheMap) {
  for (int32_t i = 0; i < 6; ++i) {
    const world::House h = world::generateHouse(21, i);
    const world::Scene scene = world::buildScene(h);
    for (int32_t grid : {3, 5, 7, 9}) {
      LocalityMapConfig cfg;
      cfg.grid = grid;
      for (size_t v = 0; v < scene.viewpoints.size(); v += 3) {
        const auto& vp = scene.viewpoints[v];
        for (int step = 0; step < 12; ++step) {
          const double heading = step * kPi / 6;
          const auto m = localityMapFromPlan(h, vp.floor, vp.x, vp.y, heading, cfg);
          const auto turned = localityMapFromPlan(h, vp.floor, vp.x, vp.y, heading + kPi / 2, cfg);
          EXPECT_EQ(rotateClockwise(m, grid), turned) << h.scan << " vp " << v << " step " << step;
        }
      }
    }
  }
}

TEST(LocalityMap, EveryCellAgreesWithTheFloorPlan) {
  const world::House h = world::generateHouse(4, 2);
  const world::Scene scene = world::buildScene(h);
  LocalityMapConfig cfg;
  cfg.grid = 9;
  for (const auto& vp : scene.viewpoints) {
    const double heading = 0.7;
    const auto m = localityMapFromPlan(h, vp.floor, vp.x, vp.y, heading, cfg);
    // The centre cell is the viewpoint's own room.
    EXPECT_EQ(m[4 * 9 + 4], roomTypeIndex(h.rooms[vp.room].type));
    for (int32_t r = 0; r < 9; ++r) {
      for (int32_t c = 0; c < 9; ++c) {
        // Independent geometry: rotate the egocentric offset by the heading by hand.
        const double fwd = (4 - r) * 0.5, right = (c - 4) * 0.5;
        const double x = vp.x + fwd * std::sin(heading) + right * std::cos(heading);
        const double y = vp.y + fwd * std::cos(heading) - right * std::sin(heading);
        const int32_t room = h.roomAt(x, y, vp.floor);
        EXPECT_EQ(m[static_cast<size_t>(r) * 9 + c], room < 0 ? kCellNone : roomTypeIndex(h.rooms[room].type));
      }
    }
  }
}

TEST(LocalityMap, LabelledGraphsUseTheNearestViewpointOnTheSameFloor) {
  LocalityMapConfig cfg;
  cfg.grid = 3;
  cfg.cellM = 1.0;
  cfg.labelRadiusM = 0.8;
  const std::vector<LabelledPoint> pts = {
      {0, 1.2, 1.5, cellOfRoomCode("k")},   // near the cell ahead
      {0, 0.9, 1.5, cellOfRoomCode("d")},   // nearer to that cell centre (0, 1)
      {1, 0, 4.5, cellOfRoomCode("b")},     // right cell, but another floor
      {0, 0, 1.6, cellOfRoomCode("h")}};    // the agent's own cell
  const auto m = localityMapFromLabels(pts, 0, 0, 1.5, 0.0, cfg);
  EXPECT_EQ(m[0 * 3 + 1], roomTypeIndex("d"));
  EXPECT_EQ(m[1 * 3 + 1], roomTypeIndex("h"));
  EXPECT_EQ(m[1 * 3 + 2], kCellUnknown);  // only a viewpoint upstairs is near
  EXPECT_EQ(m[2 * 3 + 0], kCellUnknown);
}

TEST(LocalityMap, HullsAndTheirDistances) {
  // A square with an inner point and a point on an edge: four corners, counter-clockwise.
  const auto hull = convexHull({{0, 0}, {2, 0}, {1, 1}, {2, 2}, {0, 2}, {1, 0}, {2, 2}});
  ASSERT_EQ(hull.size(), 4u);
  for (size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % 4];
    const auto& c = hull[(i + 2) % 4];
    EXPECT_GT((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]), 0) << i;
  }
  EXPECT_EQ(distanceToHull(hull, 1, 1), 0.0);
  EXPECT_EQ(distanceToHull(hull, 2, 1), 0.0);  // on an edge
  EXPECT_NEAR(distanceToHull(hull, 3, 1), 1.0, 1e-12);
  EXPECT_NEAR(distanceToHull(hull, 3, 3), std::sqrt(2.0), 1e-12);
  // Collinear points make a segment, one point stays a point, none is nowhere.
  const auto segment = convexHull({{0, 0}, {1, 1}, {2, 2}, {3, 3}});
  ASSERT_EQ(segment.size(), 2u);
  EXPECT_NEAR(distanceToHull(segment, 1, 0), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(distanceToHull(segment, 4, 3), 1.0, 1e-12);
  EXPECT_NEAR(distanceToHull(convexHull({{1, 1}}), 1, 3), 2.0, 1e-12);
  EXPECT_TRUE(std::isinf(distanceToHull({}, 0, 0)));
}

// A kitchen whose viewpoints stand at the corners of x, y in 0..2, with a cupboard at (-0.4, 1);
// a hallway with one viewpoint at (2.9, 1); a bedroom upstairs over the kitchen.
std::vector<RoomExtent> kitchenAndHall(std::vector<LabelledPoint>& viewpoints) {
  viewpoints = {{0, 0, 1.5, cellOfRoomCode("k")}, {2, 0, 1.5, cellOfRoomCode("k")}, {0, 2, 1.5, cellOfRoomCode("k")},
                {2, 2, 1.5, cellOfRoomCode("k")}, {2.9, 1, 1.5, cellOfRoomCode("h")}, {1, 1, 4.5, cellOfRoomCode("b")}};
  std::vector<RoomExtent> rooms(3);
  rooms[0].type = cellOfRoomCode("k");
  rooms[0].zMin = rooms[0].zMax = 1.5;
  rooms[0].points = {{0, 0}, {2, 0}, {0, 2}, {2, 2}, {-0.4, 1}};
  rooms[1].type = cellOfRoomCode("h");
  rooms[1].zMin = rooms[1].zMax = 1.5;
  rooms[1].points = {{2.9, 1}};
  rooms[2].type = cellOfRoomCode("b");
  rooms[2].zMin = rooms[2].zMax = 4.5;
  rooms[2].points = {{1, 1}};
  for (RoomExtent& r : rooms) r.hull = convexHull(r.points);
  return rooms;
}

TEST(LocalityMap, ExtentsLabelACellByTheRoomThatHoldsIt) {
  std::vector<LabelledPoint> viewpoints;
  const std::vector<RoomExtent> rooms = kitchenAndHall(viewpoints);
  LocalityMapConfig cfg;
  cfg.grid = 5;
  cfg.cellM = 1.0;
  cfg.labelRadiusM = 1.2;
  cfg.labels = LabelRule::kExtent;
  // Facing +y from the kitchen's middle: column c is at x = c - 1, row r at y = 3 - r.
  const auto m = localityMapFromExtents(rooms, viewpoints, 1, 1, 1.5, 0.0, cfg);
  const auto near = localityMapFromLabels(viewpoints, 1, 1, 1.5, 0.0, cfg);
  auto at = [&](const std::vector<int8_t>& cells, double x, double y) {
    return cells[static_cast<size_t>(3 - y) * 5 + static_cast<size_t>(x + 1)];
  };
  const int8_t k = cellOfRoomCode("k"), h = cellOfRoomCode("h");
  // The middle of the kitchen is 1.41 m from every viewpoint: unknown to the nearest rule.
  EXPECT_EQ(at(near, 1, 1), kCellUnknown);
  EXPECT_EQ(at(m, 1, 1), k);
  // (2, 1) is on the kitchen's edge, nearer the hallway's viewpoint (0.9 m) than any kitchen one.
  EXPECT_EQ(at(near, 2, 1), h);
  EXPECT_EQ(at(m, 2, 1), k);
  // (3, 1) is 0.1 m from the hallway's one point and 1 m outside the kitchen.
  EXPECT_EQ(at(m, 3, 1), h);
  // (-1, 1) is 0.6 m beyond the cupboard: outside every extent, and no viewpoint within 1.2 m.
  EXPECT_EQ(at(m, -1, 1), kCellUnknown);
  // (-1, 0) is 1 m from the kitchen's corner viewpoint: no extent, so the nearest rule.
  EXPECT_EQ(at(m, -1, 0), k);
  EXPECT_EQ(at(m, 3, 3), kCellUnknown);  // 1.4 m beyond the corner and 2 m from the hallway
  // The bedroom upstairs never counts, though its point is the kitchen's middle.
  for (const int8_t c : m) EXPECT_NE(c, cellOfRoomCode("b"));
  const auto upstairs = localityMapFromExtents(rooms, viewpoints, 1, 1, 4.4, 0.0, cfg);
  EXPECT_EQ(at(upstairs, 1, 1), cellOfRoomCode("b"));
  EXPECT_EQ(at(upstairs, 0, 1), cellOfRoomCode("b"));  // 1 m away, within the radius
  EXPECT_EQ(at(upstairs, 3, 1), kCellUnknown);
}

TEST(LocalityMap, BadConfigAndCodes) {
  LocalityMapConfig cfg;
  cfg.grid = 4;
  EXPECT_THROW(cfg.validate(), Error);
  cfg.grid = 5;
  cfg.cellM = 0;
  EXPECT_THROW(cfg.validate(), Error);
  EXPECT_EQ(roomTypeIndex("a"), 0);
  EXPECT_EQ(roomTypeIndex("Z"), 29);
  EXPECT_EQ(cellOfRoomCode("?"), kCellUnknown);
  EXPECT_THROW(localityMapFromPlan(twoRooms(), 0, NAN, 0, 0, LocalityMapConfig{}), Error);
}

}  // namespace
}  // namespace winnav::knowledge

#include <fstream>
#include <sstream>

#include "TestUtil.h"
#include "winnav/io/Connectivity.h"
#include "winnav/knowledge/LocalityMapTable.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::knowledge {
namespace {

TEST(LocalityMapTableFiles, BuildSaveLoadAndLookups) {
  test::TempDir dir;
  test::generateSmallWorld(dir.path() / "w", 3, 8);
  LocalityMapConfig cfg;
  cfg.grid = 7;
  const LocalityMapTable table = LocalityMapTable::build(dir.path() / "w", cfg);
  ASSERT_GT(table.size(), 10u);
  table.save(dir.path() / "maps.bin");
  const LocalityMapTable back = LocalityMapTable::load(dir.path() / "maps.bin");
  ASSERT_EQ(back.keys(), table.keys());
  EXPECT_EQ(back.config().grid, 7);
  // Every stored map equals a direct computation from the floor plan.
  const std::string key = table.keys()[table.size() / 2];
  const std::string scan = key.substr(0, key.rfind('_'));
  const world::House house = world::readHouse(dir.path() / "w" / "houses" / (scan + ".json"));
  const auto conn = io::loadConnectivity(dir.path() / "w" / "connectivity" / (scan + "_connectivity.json"));
  for (const auto& vp : conn.viewpoints) {
    if (scan + "_" + vp.id != key) continue;
    const int32_t floor = static_cast<int32_t>(std::floor(vp.pose[11] / house.floorHeightM));
    for (int32_t h = 0; h < kNumHeadings; ++h) {
      const auto direct = localityMapFromPlan(house, floor, vp.pose[3], vp.pose[7], h * kPi / 6, cfg);
      EXPECT_EQ(std::vector<int8_t>(back.map(key, h), back.map(key, h) + 49), direct) << h;
    }
  }
  EXPECT_THAT(test::errorMessage([&] { back.map("nope_x", 0); }), ::testing::HasSubstr("no viewpoint 'nope_x'"));
  EXPECT_THROW(back.map(key, 12), Error);
  // A truncated file is named.
  std::ifstream in(dir.path() / "maps.bin", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir.path() / "half.bin", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_THAT(test::errorMessage([&] { LocalityMapTable::load(dir.path() / "half.bin"); }),
              ::testing::AllOf(::testing::HasSubstr("half.bin"), ::testing::HasSubstr("truncated")));
  std::ofstream(dir.path() / "junk.bin") << "junk";
  EXPECT_THAT(test::errorMessage([&] { LocalityMapTable::load(dir.path() / "junk.bin"); }),
              ::testing::HasSubstr("not a winnav locality map file"));
}

TEST(LocalityMapTableFiles, VersionOneFilesReadAsTheNearestRule) {
  test::TempDir dir;
  std::ostringstream v1;
  v1.write("WNLM", 4);
  const uint32_t version = 1, keys = 0;
  const int32_t grid = 3;
  const double cell = 0.5, radius = 1.5;
  v1.write(reinterpret_cast<const char*>(&version), 4);
  v1.write(reinterpret_cast<const char*>(&grid), 4);
  v1.write(reinterpret_cast<const char*>(&cell), 8);
  v1.write(reinterpret_cast<const char*>(&radius), 8);
  v1.write(reinterpret_cast<const char*>(&keys), 4);
  std::ofstream(dir.path() / "v1.bin", std::ios::binary) << v1.str();
  const LocalityMapTable t = LocalityMapTable::load(dir.path() / "v1.bin");
  EXPECT_EQ(t.config().grid, 3);
  EXPECT_EQ(t.config().labels, LabelRule::kNearest);
  // A version 2 file keeps its rule; a rule byte out of range is named.
  std::string v2 = v1.str();
  v2[4] = 2;
  v2.insert(4 + 4 + 4 + 8 + 8, 1, '\1');
  std::ofstream(dir.path() / "v2.bin", std::ios::binary) << v2;
  EXPECT_EQ(LocalityMapTable::load(dir.path() / "v2.bin").config().labels, LabelRule::kExtent);
  v2[28] = 7;
  std::ofstream(dir.path() / "bad.bin", std::ios::binary) << v2;
  EXPECT_THAT(test::errorMessage([&] { LocalityMapTable::load(dir.path() / "bad.bin"); }),
              ::testing::AllOf(::testing::HasSubstr("bad.bin"), ::testing::HasSubstr("label rule 7")));
  std::ofstream(dir.path() / "v9.bin", std::ios::binary) << std::string("WNLM\x09\0\0\0", 8);
  EXPECT_THAT(test::errorMessage([&] { LocalityMapTable::load(dir.path() / "v9.bin"); }),
              ::testing::HasSubstr("version 9"));
}

TEST(LocalityMap, CellRingsAreSquaresAroundTheAgentsCell) {
  // A 5 x 5 map: the agent's cell 12, its 8 neighbours, then the 16 cells of the border.
  std::vector<int32_t> perRing(3, 0);
  for (int32_t c = 0; c < 25; ++c) ++perRing[static_cast<size_t>(cellRing(c, 5))];
  EXPECT_EQ(perRing, (std::vector<int32_t>{1, 8, 16}));
  EXPECT_EQ(cellRing(12, 5), 0);
  EXPECT_EQ(cellRing(6, 5), 1);   // row 1, col 1
  EXPECT_EQ(cellRing(13, 5), 1);  // row 2, col 3
  EXPECT_EQ(cellRing(4, 5), 2);   // a corner
  EXPECT_EQ(cellRing(22, 5), 2);  // row 4, col 2
  EXPECT_EQ(cellRing(40, 9), 0);
  EXPECT_EQ(cellRing(0, 9), 4);
  EXPECT_EQ(cellRing(0, 1), 0);
}

TEST(LocalityMapTableRealData, ExtentsKnowMoreCellsAndKeepEachViewpointsOwnRoom) {
  WINNAV_REQUIRE_REAL_DATA(root);
  LocalityMapConfig cfg;
  cfg.grid = 9;
  const std::vector<std::string> scans = {"8194nk5LbLH", "GdvgFV5R1Z5", "gZ6f7yhEvPG"};
  const LocalityMapTable nearest = LocalityMapTable::build(root, cfg, {}, scans);
  cfg.labels = LabelRule::kExtent;
  const LocalityMapTable extent = LocalityMapTable::build(root, cfg, {}, scans);
  ASSERT_EQ(extent.keys(), nearest.keys());
  const auto a = nearest.knownByRing(), b = extent.knownByRing();
  ASSERT_EQ(b.size(), 5u);
  EXPECT_GT(b[0], 0.99);
  for (size_t k = 1; k < b.size(); ++k) EXPECT_GE(b[k], a[k]) << "ring " << k;
  EXPECT_GT(b[3], a[3] + 0.05);  // the extents reach where no viewpoint is within 1.5 m
  // The centre cell of a labelled viewpoint is its own room under both rules.
  size_t labelled = 0, same = 0;
  for (const auto& key : extent.keys()) {
    if (nearest.map(key, 0)[40] < 0) continue;
    ++labelled;
    same += extent.map(key, 0)[40] == nearest.map(key, 0)[40];
  }
  EXPECT_GT(labelled, 30u);
  EXPECT_EQ(same, labelled);
  // The rule survives the file.
  test::TempDir dir;
  extent.save(dir.path() / "maps.bin");
  EXPECT_EQ(LocalityMapTable::load(dir.path() / "maps.bin").config().labels, LabelRule::kExtent);
}

TEST(LocalityMapTableRealData, LabelledMapsOfASmallScan) {
  WINNAV_REQUIRE_REAL_DATA(root);
  LocalityMapConfig cfg;
  const LocalityMapTable table = LocalityMapTable::build(root, cfg);
  EXPECT_EQ(table.size(), 10567u);
  // The centre cell of every viewpoint is its own room's label (the viewpoint itself is the
  // nearest labelled point), unless the label is region −1.
  size_t known = 0;
  for (const auto& key : table.keys()) known += table.map(key, 0)[12] >= 0;
  EXPECT_GT(known, 10400u);
}

TEST(LocalityMap, InstructedRoomIsTheLastRoomNamed) {
  EXPECT_EQ(instructedRoomType("Walk out of the bedroom, down the hall and stop in the kitchen."),
            roomTypeIndex("k"));
  EXPECT_EQ(instructedRoomType("Go past the kitchen into the Dining Room"), roomTypeIndex("d"));  // not "room"
  EXPECT_EQ(instructedRoomType("Wait in the hall."), roomTypeIndex("h"));
  EXPECT_EQ(instructedRoomType("Stop at the top of the staircase"), roomTypeIndex("s"));
  EXPECT_EQ(instructedRoomType("Enter the room on the left"), kCellUnknown);  // "room" names no type
  EXPECT_EQ(instructedRoomType("Turn left at the hallways end"), kCellUnknown);  // whole words only
  EXPECT_EQ(instructedRoomType("Walk forward and stop by the lamp"), kCellUnknown);
  EXPECT_EQ(instructedRoomType(""), kCellUnknown);
}

}  // namespace
}  // namespace winnav::knowledge

#include <cctype>
#include <set>

#include "winnav/core/RoomTypes.h"
#include "winnav/viz/LocalityMapDrawing.h"
#include "winnav/viz/RoomColours.h"

namespace {

// A room type has one colour in every picture: the plan's fill is the locality map's cell, so a
// map drawn beside its plan reads at a glance; "none" and "unknown" look like no room type.
TEST(RoomColours, OneColourPerRoomTypeInEveryPicture) {
  std::set<winnav::viz::Rgb> lowerCase;
  for (int32_t t = 0; t < winnav::kNumRoomTypes; ++t) {
    const std::string& code = winnav::roomTypeCodes()[static_cast<size_t>(t)];
    EXPECT_EQ(winnav::viz::localityCellColour(static_cast<int8_t>(t)), winnav::viz::planRoomColour(code)) << code;
    if (std::islower(static_cast<unsigned char>(code[0]))) lowerCase.insert(winnav::viz::planRoomColour(code));
  }
  EXPECT_EQ(lowerCase.size(), 25u) << "two of the common room types share a colour";
  const winnav::viz::Rgb none = winnav::viz::localityCellColour(winnav::knowledge::kCellNone);
  const winnav::viz::Rgb unknown = winnav::viz::localityCellColour(winnav::knowledge::kCellUnknown);
  EXPECT_NE(none, unknown);
  EXPECT_EQ(lowerCase.count(none), 0u);
  EXPECT_EQ(lowerCase.count(unknown), 0u);
}

TEST(RoomColours, PicturesGiveHeadingsInRadians) {
  EXPECT_EQ(winnav::viz::headingCaption(M_PI / 6), "heading 0.52 rad");
  EXPECT_EQ(winnav::viz::headingCaption(0), "heading 0.00 rad");
}

}  // namespace
