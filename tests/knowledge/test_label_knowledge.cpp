// Locality Knowledge from labelled graphs and the room adjacency matrices: exact flags on a
// hand-built dataset, agreement with the procedural floor plans, train-only counting,
// symmetry, JSON round trips, the heat-map pictures and facts of the real Matterport3D data.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "TestUtil.h"
#include "winnav/core/Angles.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/knowledge/Adjacency.h"
#include "winnav/knowledge/LabelKnowledge.h"
#include "winnav/knowledge/LocalityMap.h"
#include "winnav/viz/AdjacencyDrawing.h"
#include "winnav/world/House.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::knowledge {
namespace {

namespace fs = std::filesystem;
using test::NodeSpec;

struct LabelSpec {
  std::string id;
  std::string code;
  int32_t region = -1;
};

// vp2room_label.json of the given scans (positions from the connectivity).
void writeLabels(
    const fs::path& root,
    const std::vector<std::pair<io::ScanConnectivity, std::vector<LabelSpec>>>& scans) {
  io::Json l2i = io::Json::object();
  const std::string codes = "abcdefghijklmnoprstuvwxyzBCDSZ";
  for (size_t i = 0; i < codes.size(); ++i) l2i[std::string(1, codes[i])] = static_cast<int>(i);
  io::Json pano = io::Json::object();
  for (const auto& [sc, labels] : scans) {
    io::Json s = io::Json::object();
    for (const LabelSpec& l : labels) {
      const io::ViewpointRecord* vp = nullptr;
      for (const auto& v : sc.viewpoints) {
        if (v.id == l.id) vp = &v;
      }
      ASSERT_NE(vp, nullptr) << l.id;
      s[l.id] = {{"label", l.code},
                 {"region_index", std::to_string(l.region)},
                 {"position", {vp->pose[3], vp->pose[7], vp->pose[11]}}};
    }
    pano[sc.scan] = s;
  }
  test::writeText(root / "regions" / "vp2room_label.json",
                  io::Json{{"label_info", {{"label2index", l2i}}}, {"pano_info", pano}}.dump());
}

// "tiny" (train): bedroom (region 0) –edge– hallway (1); bathroom (2) seen from the hallway
// but three edges away through unlabelled nodes; kitchen (3) seen from the hallway two edges
// away. An excluded bathroom viewpoint sees the bedroom and must not count.
// "other" (not train): two bedrooms joined to one hallway.
io::ScanConnectivity tinyScan() {
  io::ScanConnectivity sc =
      test::makeScan("tiny",
                     {{"b0a", 0, 0, 0},
                      {"b0b", 4, 0, 0},
                      {"b0c", 1.5, 0.5, 0},
                      {"h1a", 6, 0, 0},
                      {"h1b", 8, 0, 0},
                      {"a2a", 8, 9, 0},
                      {"u6", 8, 3, 0},
                      {"exc", 3, 3, 0, false},
                      {"u8", 8, 6, 0},
                      {"u9", 10, 0, 0},
                      {"k3a", 12, 0, 0}},
                     {{0, 2}, {1, 2}, {1, 3}, {3, 4}, {4, 6}, {6, 8}, {8, 5}, {4, 9}, {9, 10}});
  const auto see = [&](int a, int b) {
    sc.viewpoints[a].visible[b] = sc.viewpoints[b].visible[a] = 1;
  };
  see(4, 5);
  see(4, 10);
  see(7, 0);
  see(6, 0);  // an unlabelled viewpoint: no room
  return sc;
}

std::vector<LabelSpec> tinyLabels() {
  return {{"b0a", "b", 0}, {"b0b", "b", 0}, {"b0c", "b", 0}, {"h1a", "h", 1},
          {"h1b", "h", 1}, {"a2a", "a", 2}, {"u6", "z", -1}, {"exc", "a", 2},
          {"u8", "z", -1}, {"u9", "z", -1}, {"k3a", "k", 3}};
}

io::ScanConnectivity otherScan() {
  return test::makeScan("other", {{"p", 0, 0, 0}, {"q", 2, 0, 0}, {"r", 4, 0, 0}},
                        {{0, 1}, {1, 2}});
}

class LabelKnowledgeFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_.path() / "root";
    const io::ScanConnectivity tiny = tinyScan(), other = otherScan();
    fs::create_directories(root_ / "connectivity");
    io::writeConnectivity(tiny, root_ / "connectivity" / "tiny_connectivity.json");
    io::writeConnectivity(other, root_ / "connectivity" / "other_connectivity.json");
    test::writeText(root_ / "connectivity" / "scans.txt", "tiny\nother\n");
    writeLabels(root_,
                {{tiny, tinyLabels()}, {other, {{"p", "b", 0}, {"q", "h", 1}, {"r", "b", 2}}}});
    const io::Json ep = {{"distance", 2.0},        {"scan", "tiny"}, {"path_id", 1},
                         {"path", {"b0a", "b0c"}}, {"heading", 0.0}, {"instructions", {"go"}}};
    test::writeText(root_ / "R2R" / "R2R_train.json", io::Json::array({ep}).dump());
  }
  const SceneKnowledge& scene(const KnowledgeSet& set, const std::string& scan) {
    for (const SceneKnowledge& s : set.scans) {
      if (s.scan == scan) return s;
    }
    throw Error("no scan " + scan);
  }
  test::TempDir dir_;
  fs::path root_;
};

TEST_F(LabelKnowledgeFiles, RoomsAreRegionsWithIncludedViewpoints) {
  const KnowledgeSet set = buildFromLabels(root_);
  EXPECT_EQ(set.source, "labels");
  EXPECT_EQ(set.parameters.at("navigableMaxHops"), kNavigableMaxHops);
  ASSERT_EQ(set.scans.size(), 2u);
  EXPECT_EQ(set.scans[0].scan, "tiny");  // scans.txt order
  const SceneKnowledge& s = scene(set, "tiny");
  ASSERT_EQ(s.rooms.size(), 4u);
  const std::vector<std::string> types = {"b", "h", "a", "k"};
  const std::vector<std::string> summaries = {"b0c", "h1a", "a2a", "k3a"};
  for (int32_t r = 0; r < 4; ++r) {
    EXPECT_EQ(s.rooms[r].id, r);
    EXPECT_EQ(s.rooms[r].regionIndex, r);
    EXPECT_EQ(s.rooms[r].type, types[r]);
    // Bedroom: centroid (1.83, 0.17) is nearest b0c; hallway: a tie, the first node wins.
    EXPECT_EQ(s.rooms[r].summaryViewpoint, summaries[r]);
  }
  EXPECT_DOUBLE_EQ(s.rooms[0].x, 1.5);
  EXPECT_DOUBLE_EQ(s.rooms[0].y, 0.5);
}

TEST_F(LabelKnowledgeFiles, RelationFlagsFollowTheRules) {
  const KnowledgeSet set = buildFromLabels(root_, {"tiny"});
  ASSERT_EQ(set.scans.size(), 1u);
  const SceneKnowledge& s = set.scans[0];
  ASSERT_EQ(s.relations.size(), 3u);
  const KnowledgeRelation& bh = s.relations[0];  // shared edge b0b–h1a
  EXPECT_EQ(bh.a, 0);
  EXPECT_EQ(bh.b, 1);
  EXPECT_TRUE(bh.connected);
  EXPECT_TRUE(bh.navigable);
  EXPECT_TRUE(bh.visible);
  EXPECT_NEAR(bh.geodesicM, std::sqrt(6.5) + 2.0, 1e-9);
  EXPECT_NEAR(bh.bearingRad, std::atan2(4.5, -0.5), 1e-9);
  const KnowledgeRelation& ha = s.relations[1];  // only seen: three edges apart
  EXPECT_EQ(ha.a, 1);
  EXPECT_EQ(ha.b, 2);
  EXPECT_FALSE(ha.connected);
  EXPECT_FALSE(ha.navigable);
  EXPECT_TRUE(ha.visible);
  EXPECT_NEAR(ha.geodesicM, 11.0, 1e-9);
  EXPECT_NEAR(ha.bearingRad, std::atan2(2.0, 9.0), 1e-9);
  const KnowledgeRelation& hk = s.relations[2];  // seen and two edges apart
  EXPECT_EQ(hk.a, 1);
  EXPECT_EQ(hk.b, 3);
  EXPECT_FALSE(hk.connected);
  EXPECT_TRUE(hk.navigable);
  EXPECT_TRUE(hk.visible);
  EXPECT_NEAR(hk.geodesicM, 6.0, 1e-9);
  EXPECT_NEAR(hk.bearingRad, kPi / 2, 1e-9);
}

TEST_F(LabelKnowledgeFiles, KnowledgeRoundTripsThroughItsFile) {
  const KnowledgeSet set = buildFromLabels(root_);
  writeKnowledge(set, dir_.path() / "k");
  const KnowledgeSet back = readKnowledge(dir_.path() / "k");
  ASSERT_EQ(back.scans.size(), set.scans.size());
  EXPECT_EQ(back.parameters, set.parameters);
  for (size_t i = 0; i < set.scans.size(); ++i) {
    ASSERT_EQ(back.scans[i].relations.size(), set.scans[i].relations.size());
    EXPECT_EQ(back.scans[i].rooms.size(), set.scans[i].rooms.size());
  }
}

TEST_F(LabelKnowledgeFiles, UnknownScanIsAnError) {
  EXPECT_THAT(test::errorMessage([&] { buildFromLabels(root_, {"nope"}); }),
              ::testing::HasSubstr("nope"));
}

TEST_F(LabelKnowledgeFiles, MatricesCountTrainScansOnlyAndAreSymmetric) {
  const KnowledgeSet set = buildFromLabels(root_);
  const std::set<std::string> train = trainScans(root_);
  EXPECT_EQ(train, std::set<std::string>{"tiny"});
  const AdjacencyMatrices m = adjacencyFromKnowledge(set, train);
  ASSERT_EQ(m.codes.size(), 30u);
  for (size_t i = 0; i < m.codes.size(); ++i)
    EXPECT_EQ(roomTypeIndex(m.codes[i]), static_cast<int8_t>(i));
  EXPECT_EQ(m.numScans, 1);
  const int32_t a = roomTypeIndex("a"), b = roomTypeIndex("b"), h = roomTypeIndex("h"),
                k = roomTypeIndex("k");
  EXPECT_EQ(m.count(AdjacencyKind::kConnected, b, h), 1);
  EXPECT_EQ(m.count(AdjacencyKind::kConnected, h, a), 0);
  EXPECT_EQ(m.count(AdjacencyKind::kNavigable, h, k), 1);
  EXPECT_EQ(m.count(AdjacencyKind::kNavigable, h, a), 0);
  EXPECT_EQ(m.count(AdjacencyKind::kVisible, a, h), 1);
  EXPECT_EQ(m.rooms[b], 1);
  const AdjacencyMatrices all = adjacencyFromKnowledge(set, {});
  EXPECT_EQ(all.numScans, 2);
  EXPECT_EQ(all.count(AdjacencyKind::kConnected, b, h),
            3);  // + two bedroom–hallway pairs of "other"
  EXPECT_EQ(all.rooms[b], 3);
  for (const AdjacencyMatrices* mm : {&m, &all}) {
    for (AdjacencyKind kind : allAdjacencyKinds()) {
      int64_t total = 0;
      for (int32_t i = 0; i < kNumRoomTypes; ++i) {
        for (int32_t j = 0; j < kNumRoomTypes; ++j) {
          EXPECT_EQ(mm->count(kind, i, j), mm->count(kind, j, i));
          total += mm->count(kind, i, j);
        }
      }
      EXPECT_GT(total, 0);
    }
  }
  // Conditional rows sum to one where the type has neighbours.
  const std::vector<double> p = conditionalMatrix(all, AdjacencyKind::kVisible);
  for (int32_t i = 0; i < kNumRoomTypes; ++i) {
    double sum = 0;
    for (int32_t j = 0; j < kNumRoomTypes; ++j)
      sum += p[static_cast<size_t>(i) * kNumRoomTypes + j];
    if (all.rooms[i] > 0) {
      EXPECT_NEAR(sum, 1.0, 1e-12) << i;
    }
  }
  EXPECT_NEAR(p[static_cast<size_t>(h) * kNumRoomTypes + b], 3.0 / 5.0, 1e-12);  // b, b, b, a, k
}

TEST(LabelKnowledgeAdjacency, SameTypePairCountsOnceOnTheDiagonal) {
  KnowledgeSet set;
  SceneKnowledge s;
  s.scan = "s";
  s.rooms.resize(3);
  s.rooms[0].type = "b", s.rooms[1].type = "b", s.rooms[2].type = "h";
  s.rooms[1].id = 1, s.rooms[2].id = 2;
  KnowledgeRelation bb{0, 1, true, false, false, 0, 0}, bh{1, 2, true, false, false, 0, 0};
  s.relations = {bb, bh};
  set.scans = {s};
  const AdjacencyMatrices m = adjacencyFromKnowledge(set, {"s"});
  const int32_t b = roomTypeIndex("b"), h = roomTypeIndex("h");
  EXPECT_EQ(m.count(AdjacencyKind::kConnected, b, b), 1);
  EXPECT_EQ(m.count(AdjacencyKind::kConnected, b, h), 1);
  // Bedroom incidences: two bedroom neighbours (one per bedroom of the pair), one hallway.
  const std::vector<double> p = conditionalMatrix(m, AdjacencyKind::kConnected);
  EXPECT_NEAR(p[static_cast<size_t>(b) * kNumRoomTypes + b], 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(p[static_cast<size_t>(h) * kNumRoomTypes + b], 1.0, 1e-12);
  EXPECT_EQ(adjacencyFromKnowledge(set, {"elsewhere"}).numScans, 0);
}

TEST_F(LabelKnowledgeFiles, MatricesRoundTripAndRejectAsymmetry) {
  const AdjacencyMatrices m = adjacencyFromKnowledge(buildFromLabels(root_), {});
  const fs::path file = dir_.path() / "adj.json";
  writeAdjacency(m, file);
  const AdjacencyMatrices back = readAdjacency(file);
  EXPECT_EQ(back.codes, m.codes);
  EXPECT_EQ(back.connected, m.connected);
  EXPECT_EQ(back.navigable, m.navigable);
  EXPECT_EQ(back.visible, m.visible);
  EXPECT_EQ(back.rooms, m.rooms);
  EXPECT_EQ(back.numScans, m.numScans);
  io::Json doc = io::readJsonFile(file);
  doc["visible"][0][7] = 5;
  test::writeText(file, doc.dump());
  EXPECT_THAT(test::errorMessage([&] { readAdjacency(file); }), ::testing::HasSubstr("symmetric"));
}

TEST_F(LabelKnowledgeFiles, HeatmapsAreWrittenAndReadable) {
  const KnowledgeSet set = buildFromLabels(root_);
  const AdjacencyMatrices m = adjacencyFromKnowledge(set, {});
  const fs::path png = dir_.path() / "heat.png";
  viz::drawAdjacencyHeatmap(m, "tiny", png);
  const cv::Mat img = cv::imread(png.string());
  ASSERT_FALSE(img.empty());
  EXPECT_GT(img.cols, img.rows);  // three panels side by side
  const fs::path one = dir_.path() / "one.png";
  viz::drawAdjacencyHeatmap(m, "tiny connected", one, {AdjacencyKind::kConnected});
  const cv::Mat oneImg = cv::imread(one.string());
  ASSERT_FALSE(oneImg.empty());
  EXPECT_LT(oneImg.cols, img.cols);
  const fs::path cmp = dir_.path() / "cmp.png";
  viz::drawAdjacencyComparison(m, "all", adjacencyFromKnowledge(set, trainScans(root_)), "train", cmp);
  EXPECT_FALSE(cv::imread(cmp.string()).empty());
}

// A small procedural world, labels known: the knowledge must agree with the floor plans.
class LabelKnowledgeWorldFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    world::WorldConfig c = world::WorldConfig::forHouses(8, 11);
    c.r2rPathsPerHouse = 4;
    c.reveriePerHouse = 2;
    world::generateWorld(dir_->path() / "w", c);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path root() { return dir_->path() / "w"; }
  static test::TempDir* dir_;
};
test::TempDir* LabelKnowledgeWorldFiles::dir_ = nullptr;

TEST_F(LabelKnowledgeWorldFiles, RoomsAndConnectionsAgreeWithTheFloorPlans) {
  const KnowledgeSet set = buildFromLabels(root());
  const auto paths = io::DatasetPaths::open(root());
  ASSERT_EQ(set.scans.size(), io::loadScanList(paths.scanList()).size());
  int64_t connected = 0;
  for (const SceneKnowledge& s : set.scans) {
    const world::House house = world::readHouse(root() / "houses" / (s.scan + ".json"));
    const io::ScanConnectivity conn = io::loadConnectivity(paths.connectivity(s.scan));
    // Rooms holding an included viewpoint, from the plan.
    std::set<int32_t> expected;
    std::map<std::string, std::array<double, 3>> pos;
    for (const auto& vp : conn.viewpoints) {
      pos[vp.id] = vp.position();
      if (!vp.included) continue;
      const int32_t floor = static_cast<int32_t>(std::floor(vp.pose[11] / house.floorHeightM));
      expected.insert(house.roomAt(vp.pose[3], vp.pose[7], floor));
    }
    std::set<int32_t> found;
    for (const KnowledgeRoom& r : s.rooms) {
      EXPECT_TRUE(found.insert(r.regionIndex).second)
          << s.scan << ": room " << r.regionIndex << " twice";
      ASSERT_GE(r.regionIndex, 0);
      ASSERT_LT(r.regionIndex, static_cast<int32_t>(house.rooms.size()));
      const world::Room& room = house.rooms[r.regionIndex];
      EXPECT_EQ(r.type, room.type);
      EXPECT_TRUE(room.rect.contains(r.x, r.y, -1e-6)) << s.scan << " " << r.summaryViewpoint;
      ASSERT_TRUE(pos.count(r.summaryViewpoint));
      EXPECT_DOUBLE_EQ(pos[r.summaryViewpoint][0], r.x);
    }
    EXPECT_EQ(found, expected) << s.scan;
    // Rooms joined by a door, or by stairs.
    std::set<std::pair<int32_t, int32_t>> doors;
    for (const world::Door& d : house.doors) {
      if (d.roomA >= 0 && d.roomB >= 0)
        doors.insert({std::min(d.roomA, d.roomB), std::max(d.roomA, d.roomB)});
    }
    for (const world::Stairs& st : house.stairs) {
      doors.insert({std::min(st.lowerRoom, st.upperRoom), std::max(st.lowerRoom, st.upperRoom)});
    }
    for (const KnowledgeRelation& rel : s.relations) {
      EXPECT_LT(rel.a, rel.b);
      EXPECT_TRUE(rel.connected || rel.navigable || rel.visible);
      const KnowledgeRoom& ra = s.rooms[rel.a];
      const KnowledgeRoom& rb = s.rooms[rel.b];
      const double straight = std::hypot(ra.x - rb.x, ra.y - rb.y, ra.z - rb.z);
      EXPECT_GE(rel.geodesicM, straight - 1e-9);  // the world's graphs are connected
      EXPECT_GE(rel.bearingRad, 0.0);
      EXPECT_LT(rel.bearingRad, kTwoPi);
      if (!rel.connected) continue;
      ++connected;
      const std::pair<int32_t, int32_t> key{std::min(ra.regionIndex, rb.regionIndex),
                                            std::max(ra.regionIndex, rb.regionIndex)};
      EXPECT_TRUE(doors.count(key))
          << s.scan << ": rooms " << key.first << ", " << key.second << " connected without a door";
    }
  }
  EXPECT_GT(connected, 0);
}

TEST_F(LabelKnowledgeWorldFiles, ResultDoesNotDependOnTheThreadCount) {
  writeKnowledge(buildFromLabels(root(), {}, 1), dir_->path() / "k1");
  writeKnowledge(buildFromLabels(root(), {}, 3), dir_->path() / "k3");
  std::ifstream a(dir_->path() / "k1" / "knowledge.json"),
      b(dir_->path() / "k3" / "knowledge.json");
  const std::string ta((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::string tb((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  EXPECT_FALSE(ta.empty());
  EXPECT_EQ(ta, tb);
}

TEST_F(LabelKnowledgeWorldFiles, TrainMatricesComeFromTrainHousesOnly) {
  const KnowledgeSet set = buildFromLabels(root());
  const std::set<std::string> train = trainScans(root());
  const AdjacencyMatrices m = adjacencyFromKnowledge(set, train);
  EXPECT_EQ(m.numScans, static_cast<int32_t>(train.size()));
  EXPECT_LT(m.numScans, static_cast<int32_t>(set.scans.size()));
}

TEST(LabelKnowledgeRealData, TrainMatricesOfMatterport3D) {
  WINNAV_REQUIRE_REAL_DATA(root);
  const std::set<std::string> train = trainScans(root);
  EXPECT_EQ(train.size(), 61u);
  const std::vector<std::string> scans(train.begin(), train.end());
  const KnowledgeSet set = buildFromLabels(root, scans);
  const AdjacencyMatrices m = adjacencyFromKnowledge(set, train);
  EXPECT_EQ(m.numScans, 61);
  int64_t rooms = 0;
  for (const SceneKnowledge& s : set.scans) rooms += static_cast<int64_t>(s.rooms.size());
  EXPECT_GT(rooms, 1000);
  const int32_t b = roomTypeIndex("b"), h = roomTypeIndex("h");
  int32_t best = -1;
  for (int32_t j = 0; j < kNumRoomTypes; ++j) {
    if (best < 0 ||
        m.count(AdjacencyKind::kConnected, b, j) > m.count(AdjacencyKind::kConnected, b, best))
      best = j;
  }
  EXPECT_EQ(best, h) << "most frequent connected partner of bedrooms: " << m.codes[best];
  for (AdjacencyKind kind : allAdjacencyKinds()) {
    for (int32_t i = 0; i < kNumRoomTypes; ++i) {
      for (int32_t j = 0; j < kNumRoomTypes; ++j)
        ASSERT_EQ(m.count(kind, i, j), m.count(kind, j, i));
    }
  }
  test::TempDir dir;
  const fs::path png = dir.path() / "mp3d_train.png";
  viz::drawAdjacencyHeatmap(m, "Matterport3D train", png);
  const cv::Mat img = cv::imread(png.string());
  ASSERT_FALSE(img.empty());
  EXPECT_GT(img.cols, 1000);
}

}  // namespace
}  // namespace winnav::knowledge
