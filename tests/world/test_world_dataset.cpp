// The procedural world written as a dataset root: determinism, graph and episode invariants,
// labels against the floor plans, the foundation's commands running on it unchanged, the
// calibration asset and the adjacency statistics.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "TestUtil.h"
#include "winnav/agents/RuleAgents.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/world/Calibration.h"
#include "winnav/world/Renderer.h"
#include "winnav/world/HouseGenerator.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::world {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

WorldConfig smallWorld(uint64_t seed) {
  WorldConfig c = WorldConfig::forHouses(8, seed);
  c.r2rPathsPerHouse = 8;
  c.reveriePerHouse = 4;
  return c;
}

std::string readAll(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A world generated once for all tests of this file.
class WorldDatasetFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    summary_ = generateWorld(dir_->path() / "w", smallWorld(5));
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path root() { return dir_->path() / "w"; }
  static test::TempDir* dir_;
  static WorldSummary summary_;
};
test::TempDir* WorldDatasetFiles::dir_ = nullptr;
WorldSummary WorldDatasetFiles::summary_;

TEST_F(WorldDatasetFiles, SameSeedSameBytes) {
  test::TempDir other;
  WorldConfig config = smallWorld(5);
  config.threads = 1;  // a different thread count must not matter either
  generateWorld(other.path() / "w", config);
  size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root())) {
    if (!entry.is_regular_file()) continue;
    const fs::path twin = other.path() / "w" / fs::relative(entry.path(), root());
    ASSERT_TRUE(fs::exists(twin)) << twin;
    EXPECT_EQ(readAll(entry.path()), readAll(twin)) << entry.path();
    ++files;
  }
  EXPECT_GT(files, 50u);
  // Another seed gives another world.
  test::TempDir third;
  generateWorld(third.path() / "w", smallWorld(6));
  EXPECT_NE(readAll(root() / "R2R" / "R2R_train.json"),
            readAll(third.path() / "w" / "R2R" / "R2R_train.json"));
}

TEST_F(WorldDatasetFiles, EpisodesAreShortestPathsOfTheRequiredShape) {
  const auto paths = io::DatasetPaths::open(root());
  const graph::GraphSet graphs = graph::GraphSet::load(paths);
  for (const char* split : {"train", "val_seen", "val_unseen"}) {
    const auto set = sim::EpisodeSet::load(paths, io::Task::kR2R, split, graphs);
    ASSERT_GT(set.records().size(), 0u) << split;
    for (const auto& ep : set.episodes()) {
      const graph::NavGraph& g = graphs.graph(ep.scanIndex);
      SCOPED_TRACE(ep.instrId);
      EXPECT_GE(ep.path.size(), 4u);
      EXPECT_LE(ep.path.size(), 7u);
      const double d = g.distanceM(ep.start, ep.goal);
      EXPECT_GE(d, 5.0);
      EXPECT_LE(d, 20.0);
      double length = 0;
      for (size_t k = 1; k < ep.path.size(); ++k) length += g.distanceM(ep.path[k - 1], ep.path[k]);
      EXPECT_NEAR(length, d, 1e-9);  // a shortest path
      EXPECT_NEAR(*set.records()[ep.record].distanceM, d, 1e-9);
      EXPECT_EQ(set.records()[ep.record].instructions.size(), 3u);
    }
  }
  // Every graph is connected.
  for (int32_t s = 0; s < graphs.numScans(); ++s) {
    const graph::NavGraph& g = graphs.graph(s);
    for (graph::NodeId n = 0; n < g.numNodes(); ++n) EXPECT_TRUE(std::isfinite(g.distanceM(0, n)));
  }
  // Test splits hold only the start and no distance, as the real ones do.
  const auto test = io::loadR2R(paths.episodes(io::Task::kR2R, "test"));
  ASSERT_FALSE(test.empty());
  for (const auto& ep : test) {
    EXPECT_EQ(ep.path.size(), 1u);
    EXPECT_FALSE(ep.distanceM.has_value());
  }
}

TEST_F(WorldDatasetFiles, LabelsMatchTheFloorPlans) {
  const auto paths = io::DatasetPaths::open(root());
  const io::RoomLabels labels = io::loadRoomLabels(paths.roomLabels());
  for (const auto& scan : io::loadScanList(paths.scanList())) {
    const House house = readHouse(root() / "houses" / (scan + ".json"));
    const auto conn = io::loadConnectivity(paths.connectivity(scan));
    for (const auto& vp : conn.viewpoints) {
      const io::RoomLabel* label = labels.find(scan, vp.id);
      ASSERT_NE(label, nullptr) << vp.id;
      const int32_t floor = static_cast<int32_t>(std::floor(vp.pose[11] / house.floorHeightM));
      const int32_t room = house.roomAt(vp.pose[3], vp.pose[7], floor);
      ASSERT_GE(room, 0);
      EXPECT_EQ(label->regionIndex, room);
      EXPECT_EQ(label->code, house.rooms[room].type);
      for (const Object& o : house.objects) {
        if (o.floor == floor && o.blocksWalking) EXPECT_FALSE(o.footprint.contains(vp.pose[3], vp.pose[7]));
      }
    }
  }
}

TEST_F(WorldDatasetFiles, FoundationCommandsRunUnchanged) {
  // The rule agents and the official evaluator, on R2R and REVERIE val_unseen.
  for (const io::Task task : {io::Task::kR2R, io::Task::kReverie}) {
    const eval::TaskData data = eval::TaskData::load(root(), task, "val_unseen");
    const auto preds = agents::runRuleAgent(agents::RuleAgent::kShortest, data, 0);
    const auto report = eval::evaluate(data.episodes, data.graphs, preds,
                                       data.objects ? &*data.objects : nullptr, "shortest");
    for (const auto& [key, value] : report.summary()) {
      if (key == "sr" || key == "spl" || key == "rgs") EXPECT_DOUBLE_EQ(value, 100) << key;
    }
    const auto random = agents::runRuleAgent(agents::RuleAgent::kRandom, data, 3);
    EXPECT_NO_THROW(eval::validateSubmission(random, data.episodes, data.graphs, "random"));
  }
}

TEST_F(WorldDatasetFiles, ReverieGoalsAreVisibleFromTheLastViewpoint) {
  const eval::TaskData data = eval::TaskData::load(root(), io::Task::kReverie, "train");
  ASSERT_GT(data.episodes.size(), 0u);
  for (const auto& ep : data.episodes.episodes()) {
    const auto& goals = data.objects->goalNodes(ep.scanIndex, *ep.objId);
    EXPECT_TRUE(std::binary_search(goals.begin(), goals.end(), ep.goal)) << ep.instrId;
  }
}

TEST_F(WorldDatasetFiles, TypicalRenderedViewsHaveOrbKeypoints) {
  const auto paths = io::DatasetPaths::open(root());
  const std::string scan = io::loadScanList(paths.scanList()).front();
  const House house = readHouse(root() / "houses" / (scan + ".json"));
  const auto conn = io::loadConnectivity(paths.connectivity(scan));
  const Renderer renderer(house, RenderConfig{});
  auto orb = cv::ORB::create(500, 1.2f, 8, 15, 0, 2, cv::ORB::HARRIS_SCORE, 15, 10);
  std::vector<int> counts;
  for (size_t v = 0; v < conn.viewpoints.size() && v < 6; ++v) {
    const auto& p = conn.viewpoints[v].pose;
    ViewImage image;
    renderer.renderView(p[3], p[7], p[11], 12 + static_cast<int32_t>(v) % 12, image);
    cv::Mat rgb(image.heightPx, image.widthPx, CV_8UC3, image.rgb.data()), grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    std::vector<cv::KeyPoint> keypoints;
    orb->detect(grey, keypoints);
    counts.push_back(static_cast<int>(keypoints.size()));
  }
  std::sort(counts.begin(), counts.end());
  EXPECT_GE(counts[counts.size() / 2], 100);  // the median view is typical
}

TEST_F(WorldDatasetFiles, RefusesToWriteIntoAForeignFolder) {
  test::TempDir dir;
  std::ofstream(dir.path() / "notes.txt") << "mine";
  EXPECT_THAT(test::errorMessage([&] { generateWorld(dir.path(), smallWorld(1)); }),
              HasSubstr("refusing to write"));
  EXPECT_EQ(readAll(dir.path() / "notes.txt"), "mine");
  // An earlier world is not written over unless replaced, and then nothing of it is left.
  test::TempDir again;
  const fs::path w = again.path() / "w";
  generateWorld(w, smallWorld(5));
  std::ofstream(w / "stale_features.hdf5") << "old";
  EXPECT_THAT(test::errorMessage([&] { generateWorld(w, smallWorld(5)); }), HasSubstr("give --force"));
  EXPECT_TRUE(fs::exists(w / "stale_features.hdf5"));
  EXPECT_NO_THROW(generateWorld(w, smallWorld(5), {}, true));
  EXPECT_FALSE(fs::exists(w / "stale_features.hdf5"));
  EXPECT_TRUE(fs::exists(w / "world.json"));
}

TEST(WorldStatistics, DefaultWorldAdjacencyResemblesMatterport) {
  test::TempDir dir;
  WorldConfig config;  // the default benchmark: 60 / 10 / 10 houses
  config.r2rPathsPerHouse = 2;
  config.reveriePerHouse = 1;
  generateWorld(dir.path(), config);
  const RoomStatistics stats = computeRoomStatistics(dir.path());
  EXPECT_GE(stats.numHouses, 55);
  const double js = adjacencyJsDivergence(stats, matterportCalibration());
  EXPECT_LT(js, 0.20);
  EXPECT_GT(js, 0.0);
  // The divergence is a divergence: zero against itself, symmetric.
  EXPECT_DOUBLE_EQ(adjacencyJsDivergence(stats, stats), 0.0);
  EXPECT_NEAR(adjacencyJsDivergence(matterportCalibration(), stats), js, 1e-12);
}

TEST(WorldStatisticsRealData, EmbeddedCalibrationMatchesTheData) {
  WINNAV_REQUIRE_REAL_DATA(shared);
  const RoomStatistics fresh = computeRoomStatistics(shared);
  const RoomStatistics& asset = matterportCalibration();
  EXPECT_EQ(fresh.numHouses, asset.numHouses);
  EXPECT_EQ(fresh.roomCounts, asset.roomCounts);
  EXPECT_EQ(fresh.adjacencyCounts, asset.adjacencyCounts);
  EXPECT_GT(asset.adjacency("b", "h"), asset.adjacency("k", "b"));  // bedrooms open onto hallways
}

// Every field of the world's configs is checked from its one declaration, and the message
// names the config, the field, the range and the value.
TEST(WorldConfigs, RejectedWithNamedField) {
  WorldConfig w;
  w.r2rPathsPerHouse = 401;
  EXPECT_THAT(test::errorMessage([&] { w.validate(); }),
              AllOf(HasSubstr("world: r2rPathsPerHouse must be in 1..400"), HasSubstr("got 401")));
  w = WorldConfig{};
  w.numTrain = 990;
  EXPECT_THAT(test::errorMessage([&] { w.validate(); }), HasSubstr("at most 999 houses, got 1010"));
  w = WorldConfig{};
  w.generator.minRooms = 12;
  w.generator.maxRooms = 8;
  EXPECT_THAT(test::errorMessage([&] { w.validate(); }), HasSubstr("generator: minRooms must be <= maxRooms"));
  w = WorldConfig{};
  w.scene.spacingM = std::nan("");
  EXPECT_THAT(test::errorMessage([&] { w.validate(); }), HasSubstr("scene: spacingM must be a finite number"));
  w = WorldConfig{};
  w.renderConfig.heightPx = 5000;
  EXPECT_THAT(test::errorMessage([&] { w.validate(); }), HasSubstr("RenderConfig: heightPx must be in 1..4096"));
  EXPECT_NO_THROW(WorldConfig{}.validate());
  EXPECT_NO_THROW(WorldConfig::forHouses(4, 2).validate());
}

TEST(HouseFilesBad, RejectedWithNamedField) {
  const fs::path bad = test::dataDir() / "bad" / "houses";
  EXPECT_THAT(test::errorMessage([&] { readHouse(bad / "door_room_out_of_range.json"); }),
              AllOf(HasSubstr("door_room_out_of_range.json"), HasSubstr("field 'doors'[0]"),
                    HasSubstr("no room 7")));
  EXPECT_THAT(test::errorMessage([&] { readHouse(bad / "inverted_rect.json"); }),
              AllOf(HasSubstr("field 'rooms'[1]"), HasSubstr("x0 < x1")));
  EXPECT_THAT(test::errorMessage([&] { readHouse(bad / "truncated.json"); }),
              HasSubstr("not valid JSON"));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"unknown_room_type.json", "unknown room code 'bogus'"},
      {"floors_overflow.json", "field 'numFloors': must be 1..8"},
      {"door_height.json", "field 'height': must be in (0, ceilingHeight]"},
      {"door_same_room.json", "two different rooms"},
      {"door_off_wall.json", "does not lie on a wall of room"},
      {"duplicate_objid.json", "objId 0 is used twice"},
      {"huge_room.json", "within ±1000 m"}};
  for (const auto& [name, message] : cases) {
    const fs::path file = bad / name;
    EXPECT_THAT(test::errorMessage([&] { readHouse(file); }), AllOf(HasSubstr(name), HasSubstr(message)));
  }
  // A house the generator wrote passes every check.
  test::TempDir dir;
  writeHouse(generateHouse(9, 3), dir.path() / "h.json");
  EXPECT_NO_THROW(readHouse(dir.path() / "h.json"));
}

}  // namespace
}  // namespace winnav::world
