// Augmented instructions (`winnav augment`): only train scans are described, the paths have
// R2R's shape and resolve against the graphs, the output is deterministic in the seed, and a
// Matterport3D scan becomes a House with rooms, floors, doors and objects from its labels.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include "TestUtil.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/eval/TaskData.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/sim/EpisodeSet.h"
#include "winnav/sim/ObjectIndex.h"
#include "winnav/world/House.h"
#include "winnav/world/Augment.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::world {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string readAll(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Scans of the R2R splits of a root.
std::set<std::string> scansOf(const fs::path& root, const std::string& split) {
  std::set<std::string> out;
  for (const io::EpisodeRecord& r : io::loadR2R(root / "R2R" / ("R2R_" + split + ".json"))) out.insert(r.scan);
  return out;
}

// What every augmented file must satisfy: train scans only, R2R-shaped paths on navigable
// edges, fresh path ids, non-trivial instructions.
void expectValidAugmentation(const fs::path& root, const fs::path& file, int32_t instructionsPerPath) {
  const std::vector<io::EpisodeRecord> records = io::loadR2R(file);
  ASSERT_FALSE(records.empty());
  const std::set<std::string> train = scansOf(root, "train");
  std::set<std::string> held = scansOf(root, "val_unseen");
  if (fs::exists(root / "R2R" / "R2R_test.json")) {
    const auto test = scansOf(root, "test");
    held.insert(test.begin(), test.end());
  }
  std::set<int64_t> ids;
  std::vector<std::string> scans;
  for (const io::EpisodeRecord& r : records) {
    EXPECT_TRUE(train.count(r.scan)) << r.scan;
    EXPECT_FALSE(held.count(r.scan)) << r.scan << " is an evaluation scan";
    EXPECT_GE(r.pathId, kAugmentPathIdBase);
    EXPECT_TRUE(ids.insert(r.pathId).second) << r.pathId;
    EXPECT_GE(r.path.size(), 4u);
    EXPECT_LE(r.path.size(), 7u);
    ASSERT_TRUE(r.distanceM.has_value());
    EXPECT_GE(*r.distanceM, 5.0);
    EXPECT_LE(*r.distanceM, 20.0);
    ASSERT_EQ(r.instructions.size(), static_cast<size_t>(instructionsPerPath));
    for (const std::string& text : r.instructions) EXPECT_GE(std::count(text.begin(), text.end(), ' '), 4) << text;
    scans.push_back(r.scan);
  }
  // Every step is a navigable edge of an included viewpoint (resolve checks and throws).
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const graph::GraphSet graphs =
      graph::GraphSet::load(paths, std::vector<std::string>(train.begin(), train.end()));
  EXPECT_NO_THROW(sim::EpisodeSet::resolve(records, io::Task::kR2R, file.string(), graphs));
}

// What every augmented REVERIE file must satisfy: train scans only, ids "<path_id>_<objId>",
// paths of 5–7 viewpoints that end at the nearest viewpoint seeing the goal object (no earlier
// step sees it), none of the split's own (start, object) pairs, and a resolvable episode set.
void expectValidRemoteObjects(const fs::path& root, const fs::path& file, int32_t instructionsPerItem) {
  const std::vector<io::EpisodeRecord> records = io::loadReverie(file);
  ASSERT_FALSE(records.empty());
  std::set<std::string> train, held;
  std::set<std::pair<std::string, int64_t>> own;
  for (const io::EpisodeRecord& r : io::loadReverie(root / "REVERIE" / "REVERIE_train.json")) {
    train.insert(r.scan);
    own.insert({r.path.front(), *r.objId});
  }
  for (const io::EpisodeRecord& r : io::loadReverie(root / "REVERIE" / "REVERIE_val_unseen.json")) held.insert(r.scan);
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const std::vector<std::string> scans(train.begin(), train.end());
  const graph::GraphSet graphs = graph::GraphSet::load(paths, scans);
  const sim::ObjectIndex objects(graphs, io::loadBBoxDir(paths.bboxDir(), scans));
  std::set<std::string> ids;
  for (const io::EpisodeRecord& r : records) {
    ASSERT_TRUE(r.objId.has_value()) << r.id;
    EXPECT_EQ(r.id, std::to_string(r.pathId) + "_" + std::to_string(*r.objId));
    EXPECT_GE(r.pathId, kAugmentPathIdBase);
    EXPECT_TRUE(ids.insert(r.id).second) << r.id;
    EXPECT_TRUE(train.count(r.scan)) << r.scan;
    EXPECT_FALSE(held.count(r.scan)) << r.scan << " is an evaluation scan";
    EXPECT_FALSE(own.count({r.path.front(), *r.objId})) << r.id << " repeats a REVERIE train item";
    EXPECT_GE(r.path.size(), 5u);
    EXPECT_LE(r.path.size(), 7u);
    ASSERT_EQ(r.instructions.size(), static_cast<size_t>(instructionsPerItem));
    const int32_t scan = *graphs.find(r.scan);
    const graph::NavGraph& g = graphs.graph(scan);
    const std::vector<graph::NodeId>& goals = objects.goalNodes(scan, *r.objId);
    const graph::NodeId start = *g.find(r.path.front()), end = *g.find(r.path.back());
    EXPECT_TRUE(std::binary_search(goals.begin(), goals.end(), end)) << r.id << ": the end does not see the object";
    for (size_t k = 0; k + 1 < r.path.size(); ++k) {
      EXPECT_FALSE(std::binary_search(goals.begin(), goals.end(), *g.find(r.path[k]))) << r.id << " step " << k;
    }
    for (const graph::NodeId n : goals) EXPECT_LE(g.distanceM(start, end), g.distanceM(start, n) + 1e-9) << r.id;
  }
  EXPECT_NO_THROW(sim::EpisodeSet::resolve(records, io::Task::kReverie, file.string(), graphs));
}

// A procedural root of 6 houses at dir/w.
WorldConfig smallWorld(const test::TempDir& dir, int32_t r2rPerHouse, int32_t reveriePerHouse) {
  WorldConfig w = WorldConfig::forHouses(6, 4);
  w.r2rPathsPerHouse = r2rPerHouse;
  w.reveriePerHouse = reveriePerHouse;
  generateWorld(dir.path() / "w", w);
  return w;
}

TEST(Augment, ProceduralRootDescribesOnlyTrainHousesDeterministically) {
  test::TempDir dir;
  const WorldConfig w = smallWorld(dir, 6, 2);
  AugmentConfig c;
  c.paths = 60;
  c.instructions = 2;
  const AugmentReport r = writeAugmented(dir.path() / "w", c, dir.path() / "a.json");
  EXPECT_EQ(r.scans.size(), static_cast<size_t>(w.numTrain));
  EXPECT_GE(r.paths, 50);  // small houses may run out of R2R-shaped pairs
  EXPECT_EQ(r.instructions, 2 * r.paths);
  expectValidAugmentation(dir.path() / "w", dir.path() / "a.json", 2);
  // Same seed, same bytes (whatever the thread count); another seed, other paths.
  c.threads = 1;
  writeAugmented(dir.path() / "w", c, dir.path() / "b.json");
  EXPECT_EQ(readAll(dir.path() / "a.json"), readAll(dir.path() / "b.json"));
  c.seed = 9;
  writeAugmented(dir.path() / "w", c, dir.path() / "c.json");
  EXPECT_NE(readAll(dir.path() / "a.json"), readAll(dir.path() / "c.json"));
  // R2R's own (start, goal) pairs are not repeated.
  std::set<std::pair<std::string, std::string>> r2r;
  for (const io::EpisodeRecord& e : io::loadR2R(dir.path() / "w" / "R2R" / "R2R_train.json"))
    r2r.insert({e.path.front(), e.path.back()});
  for (const io::EpisodeRecord& e : io::loadR2R(dir.path() / "a.json"))
    EXPECT_FALSE(r2r.count({e.path.front(), e.path.back()})) << e.pathId;
}

TEST(Augment, ReverieItemsOnProceduralHousesNameTheirGoalObject) {
  test::TempDir dir;
  const WorldConfig w = smallWorld(dir, 2, 4);
  AugmentConfig c;
  c.task = io::Task::kReverie;
  c.paths = 40;
  c.instructions = 2;
  const AugmentReport r = writeAugmented(dir.path() / "w", c, dir.path() / "a.json");
  EXPECT_EQ(r.scans.size(), static_cast<size_t>(w.numTrain));
  EXPECT_GE(r.paths, 30);
  EXPECT_EQ(r.instructions, 2 * r.paths);
  expectValidRemoteObjects(dir.path() / "w", dir.path() / "a.json", 2);
  // Each instruction names its goal object's room (the floor plan's room of the object).
  for (const io::EpisodeRecord& e : io::loadReverie(dir.path() / "a.json")) {
    const House house = readHouse(dir.path() / "w" / "houses" / (e.scan + ".json"));
    const Object& goal = house.objects.at(static_cast<size_t>(*e.objId));
    ASSERT_EQ(goal.objId, *e.objId);
    const std::string room = roomTypeName(house.rooms.at(static_cast<size_t>(goal.room)).type);
    for (const std::string& text : e.instructions) {
      std::string lower = text;
      std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char ch) { return std::tolower(ch); });
      EXPECT_THAT(lower, HasSubstr(room)) << e.id;
    }
  }
  // Deterministic in the seed; the R2R file of the same root is another file.
  c.threads = 1;
  writeAugmented(dir.path() / "w", c, dir.path() / "b.json");
  EXPECT_EQ(readAll(dir.path() / "a.json"), readAll(dir.path() / "b.json"));
  EXPECT_THAT(test::errorMessage([&] { io::loadR2R(dir.path() / "a.json"); }),
              HasSubstr("entry 0: field 'objId': an R2R entry has no goal object"));
  c.task = io::Task::kR2R;
  writeAugmented(dir.path() / "w", c, dir.path() / "r.json");
  EXPECT_THAT(test::errorMessage([&] { io::loadReverie(dir.path() / "r.json"); }),
              HasSubstr("an R2R file? read it as --task r2r"));
}

TEST(Augment, BadConfigAndRootsAreRefusedByName) {
  test::TempDir dir;
  AugmentConfig c;
  c.paths = 0;
  EXPECT_THAT(test::errorMessage([&] { writeAugmented(dir.path(), c, dir.path() / "a.json"); }),
              HasSubstr("augment: paths must be in 1..500000, got 0"));
  c.paths = 10;
  EXPECT_THAT(test::errorMessage([&] { writeAugmented(dir.path() / "nowhere", c, dir.path() / "a.json"); }),
              HasSubstr("nowhere"));
  EXPECT_FALSE(fs::exists(dir.path() / "a.json"));
}

// A hand-built Matterport3D scan: a kitchen (0, 1) and a hallway (2, 3) on the ground floor,
// an unlabelled viewpoint (4) beside the hallway, and a bedroom (5, 6) one floor up.
TEST(Augment, MatterportScanBecomesAHouseWithFloorsDoorsAndObjects) {
  const io::ScanConnectivity scan = test::makeScan(
      "S", {{"k0", 0, 0, 1.5}, {"k1", 2, 0, 1.5}, {"h0", 4, 0, 1.5}, {"h1", 6, 0, 1.5}, {"u", 6.5, 1, 1.5},
            {"b0", 6, 0, 4.6}, {"b1", 8, 0, 4.6}},
      {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {3, 5}, {5, 6}});
  io::RoomLabels labels;
  auto label = [&](const std::string& vp, const std::string& code, int32_t region, double x, double y, double z) {
    io::RoomLabel l;
    l.code = code;
    l.regionIndex = region;
    l.position = {x, y, z};
    labels.scans["S"][vp] = l;
  };
  label("k0", "k", 3, 0, 0, 1.5);
  label("k1", "k", 3, 2, 0, 1.5);
  label("h0", "h", 7, 4, 0, 1.5);
  label("h1", "h", 7, 6, 0, 1.5);
  label("u", "-", -1, 6.5, 1, 1.5);
  label("b0", "b", 1, 6, 0, 4.6);
  label("b1", "b", 1, 8, 0, 4.6);
  io::ViewpointObjects seen;
  seen.scan = "S";
  seen.viewpoint = "k1";
  io::BBoxObject fridge;
  fridge.objId = 42;
  fridge.name = "fridge";
  seen.objects = {fridge};
  io::ObjectPositions positions;
  positions["S"][42] = {2.5, 0.5, 0.9};
  test::TempDir dir;
  std::ofstream(dir.path() / "map.tsv") << "index\traw_category\tmpcat40index\tmpcat40\n1\tfridge\t37\tappliances\n";
  const io::CategoryMapping mapping = io::CategoryMapping::load(dir.path() / "map.tsv");

  const DescribedScan d = describeMatterportScan(scan, labels, {seen}, positions, &mapping);
  ASSERT_EQ(d.house.rooms.size(), 3u);
  EXPECT_EQ(d.house.rooms[0].type, "k");
  EXPECT_EQ(d.house.rooms[1].type, "h");
  EXPECT_EQ(d.house.rooms[2].type, "b");
  EXPECT_EQ(d.house.numFloors, 2);
  EXPECT_EQ(d.house.rooms[0].floor, 0);
  EXPECT_EQ(d.house.rooms[1].floor, 0);
  EXPECT_EQ(d.house.rooms[2].floor, 1);
  EXPECT_NEAR(d.house.floorHeightM, 3.1, 1e-9);
  EXPECT_DOUBLE_EQ(d.house.rooms[0].rect.x0, -0.5);
  EXPECT_DOUBLE_EQ(d.house.rooms[0].rect.x1, 2.5);
  // The unlabelled viewpoint stands in the nearest labelled one's room.
  EXPECT_EQ(d.steps[4].room, 1);
  // One door, between kitchen and hallway, across the edge k1-h0 (the stairs join two floors).
  ASSERT_EQ(d.house.doors.size(), 1u);
  EXPECT_EQ(d.house.doors[0].roomA, 0);
  EXPECT_EQ(d.house.doors[0].roomB, 1);
  EXPECT_DOUBLE_EQ(d.house.doors[0].centerX(), 3.0);
  EXPECT_TRUE(d.house.doors[0].vertical());
  ASSERT_EQ(d.house.objects.size(), 1u);
  EXPECT_EQ(d.house.objects[0].room, 0);
  EXPECT_EQ(d.house.objects[0].category, "appliances");
  EXPECT_NEAR(d.house.objects[0].z0, 0.6, 1e-9);  // 0.9 m centre, the floor 1.5 m below the camera
  // The generator reads it: a path from the kitchen up to the bedroom.
  std::vector<PathStep> path{d.steps[0], d.steps[1], d.steps[2], d.steps[3], d.steps[5], d.steps[6]};
  Rng rng(3);
  const auto texts = describePath(d.house, joinSameTypeRooms(d.house, path), 0.0, 3, rng);
  ASSERT_EQ(texts.size(), 3u);
  for (const Instruction& i : texts) {
    EXPECT_THAT(i.text, ::testing::AnyOf(HasSubstr("stairs"), HasSubstr("bedroom"))) << i.text;
    EXPECT_THAT(i.mentionedRooms, ::testing::Each(::testing::AllOf(::testing::Ge(0), ::testing::Le(2))));
  }
  // A scan with no labelled viewpoint is refused by name.
  EXPECT_THAT(test::errorMessage([&] { describeMatterportScan(scan, io::RoomLabels{}, {}, positions, nullptr); }),
              HasSubstr("scan 'S': no viewpoint has a room label"));
}

TEST(Augment, MatterportTrainScansOnly) {
  WINNAV_REQUIRE_REAL_DATA(root);
  test::TempDir dir;
  AugmentConfig c;
  c.paths = 200;
  const AugmentReport r = writeAugmented(root, c, dir.path() / "aug.json");
  EXPECT_EQ(r.scans.size(), 61u);  // R2R train's 61 scans; val_unseen and test use none of them
  EXPECT_EQ(r.paths, 200);
  expectValidAugmentation(root, dir.path() / "aug.json", 1);
}

TEST(Augment, MatterportReverieItemsOnTrainScansOnly) {
  WINNAV_REQUIRE_REAL_DATA(root);
  test::TempDir dir;
  AugmentConfig c;
  c.task = io::Task::kReverie;
  c.paths = 200;
  const AugmentReport r = writeAugmented(root, c, dir.path() / "aug.json");
  EXPECT_EQ(r.scans.size(), 60u);  // REVERIE train's 60 scans
  EXPECT_EQ(r.paths, 200);
  expectValidRemoteObjects(root, dir.path() / "aug.json", 1);
}

}  // namespace
}  // namespace winnav::world
