// Image-based Locality Knowledge (paper III-C): on a hand-built two-room house the ORB builder
// finds one summary viewpoint per room and their door; it is deterministic; the scoring
// against labels gives hand-computed numbers; bad configs throw.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <set>

#include "../TestUtil.h"
#include "../world/HouseFixtures.h"
#include "winnav/core/Error.h"
#include "winnav/graph/NavGraph.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/knowledge/ImageKnowledge.h"
#include "winnav/world/SceneGraph.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::knowledge {
namespace {

using world::Material;

// The shared two-room house without its outside door, its plant and its chest of drawers.
world::House twoRooms() {
  world::House h = test::twoRoomHouse("image_two_rooms");
  h.doors.resize(1);
  h.objects.erase(std::remove_if(h.objects.begin(), h.objects.end(),
                                 [](const world::Object& o) { return o.objId == 4 || o.objId == 6; }),
                  h.objects.end());
  return h;
}

PanoramaClassifier fixedType() {
  return [](const std::vector<world::ViewImage>& views) {
    EXPECT_EQ(views.size(), 36u);
    return std::pair<std::string, double>("k", 1.0);
  };
}

struct Built {
  world::House house;
  world::Scene scene;
  SceneKnowledge knowledge;
};

Built buildTwoRooms(const ImageBuilderConfig& config) {
  Built b;
  b.house = twoRooms();
  b.scene = world::buildScene(b.house);
  b.scene.connectivity.scan = b.house.scan;
  b.knowledge = buildSceneFromImages(b.house, b.scene.connectivity, config, fixedType());
  return b;
}

// The defaults: the sweep's choice on the default world (depth-guided matching).
ImageBuilderConfig testConfig() {
  ImageBuilderConfig c;
  c.threads = 2;
  return c;
}

void expectTwoRoomsAndTheirDoor(const Built& b) {
  ASSERT_GE(b.scene.viewpoints.size(), 4u);
  ASSERT_EQ(b.knowledge.rooms.size(), 2u);
  std::set<int32_t> trueRooms;
  for (const KnowledgeRoom& r : b.knowledge.rooms) {
    EXPECT_EQ(r.type, "k");
    EXPECT_EQ(r.regionIndex, -1);
    trueRooms.insert(b.house.roomAt(r.x, r.y, 0));
  }
  EXPECT_EQ(trueRooms, (std::set<int32_t>{0, 1}));
  ASSERT_EQ(b.knowledge.relations.size(), 1u);
  const KnowledgeRelation& rel = b.knowledge.relations.front();
  EXPECT_EQ(rel.a, 0);
  EXPECT_EQ(rel.b, 1);
  EXPECT_TRUE(rel.connected);
  EXPECT_GT(rel.geodesicM, 0.0);
  const KnowledgeRoom& ra = b.knowledge.rooms[0];
  const KnowledgeRoom& rb = b.knowledge.rooms[1];
  EXPECT_GE(rel.geodesicM, std::hypot(rb.x - ra.x, rb.y - ra.y) - 1e-9);
  EXPECT_NEAR(rel.bearingRad,
              std::fmod(std::atan2(rb.x - ra.x, rb.y - ra.y) + 2 * M_PI, 2 * M_PI), 1e-9);
}

TEST(ImageKnowledge, TwoRoomHouseGivesTwoRoomsAndTheirDoor) {
  expectTwoRoomsAndTheirDoor(buildTwoRooms(testConfig()));
}

// Depth-guided matching separates the rooms: every pair of viewpoints inside one room shares
// more verified matches than any pair on the two sides of the wall; the image-only homography
// check verifies far fewer of the same-room matches (why depth is the default).
TEST(ImageKnowledge, DepthGuidedMatchesSeparateTheRooms) {
  const world::House h = twoRooms();
  const world::Scene scene = world::buildScene(h);
  const auto all = sampleCandidates(scene.connectivity, 0.0, 0.0);
  ImageBuilderConfig homography = testConfig();
  homography.geometricCheck = GeometricCheck::kHomography;
  const MatchTable depth = matchCandidates(h, scene.connectivity, all, {0.9}, testConfig());
  const MatchTable image = matchCandidates(h, scene.connectivity, all, {0.9}, homography);
  const size_t n = all.size();
  const world::Door& door = h.doors.front();
  auto byDoor = [&](const world::SceneViewpoint& v) {  // looks through the door
    return std::hypot(v.x - door.centerX(), v.y - door.centerY()) < 1.2;
  };
  int32_t minSame = std::numeric_limits<int32_t>::max(), maxOther = -1;
  int64_t sameDepth = 0, sameImage = 0;
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      const auto& a = scene.viewpoints[all[i]];
      const auto& b = scene.viewpoints[all[j]];
      if (byDoor(a) || byDoor(b)) continue;
      const int32_t m = depth.counts[0][i * n + j];
      if (h.roomAt(a.x, a.y, 0) == h.roomAt(b.x, b.y, 0)) {
        minSame = std::min(minSame, m);
        sameDepth += m;
        sameImage += image.counts[0][i * n + j];
      } else {
        maxOther = std::max(maxOther, m);
      }
    }
  }
  ASSERT_NE(minSame, std::numeric_limits<int32_t>::max());
  ASSERT_GE(maxOther, 0);
  EXPECT_GT(minSame, maxOther);
  EXPECT_GT(minSame, 50);
  EXPECT_LT(2 * sameImage, sameDepth);
}

TEST(ImageKnowledge, SameInputsGiveTheSameKnowledge) {
  ImageBuilderConfig one = testConfig();
  one.threads = 1;
  const Built a = buildTwoRooms(testConfig());
  const Built b = buildTwoRooms(one);
  ASSERT_EQ(a.knowledge.rooms.size(), b.knowledge.rooms.size());
  for (size_t r = 0; r < a.knowledge.rooms.size(); ++r) {
    EXPECT_EQ(a.knowledge.rooms[r].summaryViewpoint, b.knowledge.rooms[r].summaryViewpoint);
  }
  ASSERT_EQ(a.knowledge.relations.size(), b.knowledge.relations.size());
  for (size_t r = 0; r < a.knowledge.relations.size(); ++r) {
    EXPECT_EQ(a.knowledge.relations[r].a, b.knowledge.relations[r].a);
    EXPECT_EQ(a.knowledge.relations[r].b, b.knowledge.relations[r].b);
    EXPECT_EQ(a.knowledge.relations[r].visible, b.knowledge.relations[r].visible);
    EXPECT_EQ(a.knowledge.relations[r].geodesicM, b.knowledge.relations[r].geodesicM);
  }
  // The match table itself is reproducible, whatever the thread count.
  const auto cands = sampleCandidates(a.scene.connectivity, 1.0, 2.0);
  const MatchTable ta = matchCandidates(a.house, a.scene.connectivity, cands, {0.75}, testConfig());
  const MatchTable tb = matchCandidates(a.house, a.scene.connectivity, cands, {0.75}, one);
  EXPECT_EQ(ta.counts, tb.counts);
}

TEST(ImageKnowledge, CandidatesKeepTheirSeparation) {
  const world::House h = twoRooms();
  const world::Scene scene = world::buildScene(h);
  const auto all = sampleCandidates(scene.connectivity, 0.0, 0.0);
  EXPECT_EQ(all.size(), scene.viewpoints.size());
  const auto cands = sampleCandidates(scene.connectivity, 1.0, 3.0);
  EXPECT_LT(cands.size(), all.size());
  const graph::NavGraph nav = graph::NavGraph::build(scene.connectivity);
  for (size_t i = 0; i < cands.size(); ++i) {
    for (size_t j = i + 1; j < cands.size(); ++j) EXPECT_GE(nav.distanceM(cands[i], cands[j]), 3.0);
  }
}

// A line of five viewpoints 0-1-2-3-4 (2 m apart); rooms by label: {0, 1} region 0 "b",
// {2} region 1 "h", {3, 4} region 2 "k". True connected room pairs: (0, 1), (1, 2).
io::ScanConnectivity lineGraph() {
  io::ScanConnectivity g;
  g.scan = "line";
  const int32_t n = 5;
  for (int32_t i = 0; i < n; ++i) {
    io::ViewpointRecord r;
    r.id = "v" + std::to_string(i);
    r.pose = {1, 0, 0, 2.0 * i, 0, 1, 0, 0, 0, 0, 1, 1.5, 0, 0, 0, 1};
    r.included = true;
    r.visible.assign(n, 0);
    r.unobstructed.assign(n, 0);
    g.viewpoints.push_back(r);
  }
  for (int32_t i = 0; i + 1 < n; ++i) {
    g.viewpoints[i].unobstructed[i + 1] = g.viewpoints[i + 1].unobstructed[i] = 1;
  }
  return g;
}

io::RoomLabels lineLabels() {
  io::RoomLabels labels;
  const std::array<std::pair<const char*, int32_t>, 5> rooms{
      {{"b", 0}, {"b", 0}, {"h", 1}, {"k", 2}, {"k", 2}}};
  for (int32_t i = 0; i < 5; ++i) {
    io::RoomLabel l;
    l.code = rooms[i].first;
    l.regionIndex = rooms[i].second;
    labels.scans["line"]["v" + std::to_string(i)] = l;
  }
  return labels;
}

TEST(ImageKnowledge, ScoringCountsRoomsTypesAndAdjacency) {
  // Summaries at v0 ("b", right), v1 ("b", a duplicate of region 0, type right), v3 ("l",
  // wrong type); region 1 is missed. Relations: (v0, v3) and (v1, v3) both claim the false
  // region pair (0, 2); (v0, v1) lies inside one region and is no claim.
  SceneKnowledge k;
  k.scan = "line";
  for (const auto& [vp, type] : std::vector<std::pair<std::string, std::string>>{
           {"v0", "b"}, {"v1", "b"}, {"v3", "l"}}) {
    KnowledgeRoom r;
    r.id = static_cast<int32_t>(k.rooms.size());
    r.summaryViewpoint = vp;
    r.type = type;
    k.rooms.push_back(r);
  }
  KnowledgeRelation r01{0, 1, true, false, true, 2.0, 0.0};
  KnowledgeRelation r02{0, 2, true, false, false, 6.0, 0.0};
  KnowledgeRelation r12{1, 2, true, false, false, 4.0, 0.0};
  k.relations = {r01, r02, r12};
  const KnowledgeScore s = scoreKnowledge(k, lineGraph(), lineLabels());
  EXPECT_EQ(s.rooms, 3);
  EXPECT_EQ(s.summaries, 3);
  EXPECT_DOUBLE_EQ(s.roomRecall, 2.0 / 3.0);           // regions 0 and 2
  EXPECT_DOUBLE_EQ(s.onePerRoomPrecision, 1.0 / 3.0);  // only v3 is alone in its room
  EXPECT_DOUBLE_EQ(s.typeAccuracy, 2.0 / 3.0);
  EXPECT_EQ(s.predictedPairs, 1);  // (0, 2), deduplicated
  EXPECT_EQ(s.truePairs, 2);
  EXPECT_EQ(s.correctPairs, 0);
  EXPECT_DOUBLE_EQ(s.adjacencyF1, 0.0);

  // A perfect build: one summary per room, the two true adjacencies.
  SceneKnowledge perfect;
  perfect.scan = "line";
  for (const auto& [vp, type] : std::vector<std::pair<std::string, std::string>>{
           {"v0", "b"}, {"v2", "h"}, {"v4", "k"}}) {
    KnowledgeRoom r;
    r.id = static_cast<int32_t>(perfect.rooms.size());
    r.summaryViewpoint = vp;
    r.type = type;
    perfect.rooms.push_back(r);
  }
  perfect.relations = {KnowledgeRelation{0, 1, true, false, true, 4.0, 0.0},
                       KnowledgeRelation{1, 2, true, true, true, 4.0, 0.0}};
  const KnowledgeScore p = scoreKnowledge(perfect, lineGraph(), lineLabels());
  EXPECT_DOUBLE_EQ(p.roomRecall, 1.0);
  EXPECT_DOUBLE_EQ(p.onePerRoomPrecision, 1.0);
  EXPECT_DOUBLE_EQ(p.typeAccuracy, 1.0);
  EXPECT_DOUBLE_EQ(p.adjacencyPrecision, 1.0);
  EXPECT_DOUBLE_EQ(p.adjacencyRecall, 1.0);
  EXPECT_DOUBLE_EQ(p.adjacencyF1, 1.0);

  // Micro average of the two.
  KnowledgeScore total;
  addScore(total, s);
  addScore(total, p);
  EXPECT_EQ(total.rooms, 6);
  EXPECT_DOUBLE_EQ(total.roomRecall, 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(total.adjacencyPrecision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(total.adjacencyRecall, 2.0 / 4.0);
}

TEST(ImageKnowledge, ScoringAScanWithoutLabelsThrows) {
  SceneKnowledge k;
  k.scan = "other";
  io::ScanConnectivity g = lineGraph();
  g.scan = "other";
  EXPECT_THROW(scoreKnowledge(k, g, lineLabels()), Error);
}

TEST(ImageKnowledge, BadConfigThrows) {
  EXPECT_NO_THROW(ImageBuilderConfig{}.validate());
  auto bad = [](auto edit) {
    ImageBuilderConfig c;
    edit(c);
    return c;
  };
  EXPECT_THROW(bad([](ImageBuilderConfig& c) { c.ratio = 0; }).validate(), Error);
  EXPECT_THROW(bad([](ImageBuilderConfig& c) { c.ratio = 1.5; }).validate(), Error);
  EXPECT_THROW(bad([](ImageBuilderConfig& c) { c.minSeparationM = -1; }).validate(), Error);
  EXPECT_THROW(bad([](ImageBuilderConfig& c) { c.minMatchesSameRoom = 0; }).validate(), Error);
  EXPECT_THROW(bad([](ImageBuilderConfig& c) { c.minInliers = 3; }).validate(), Error);
  EXPECT_THROW(bad([](ImageBuilderConfig& c) { c.orbFeatures = 0; }).validate(), Error);
  EXPECT_THROW(bad([](ImageBuilderConfig& c) { c.threads = 0; }).validate(), Error);
  EXPECT_THROW(bad([](ImageBuilderConfig& c) { c.closeM = std::nan(""); }).validate(), Error);
  EXPECT_THROW(bad([](ImageBuilderConfig& c) { c.guideRadiusPx = 0; }).validate(), Error);
  EXPECT_THROW(bad([](ImageBuilderConfig& c) { c.maxHammingDistance = 300; }).validate(), Error);
  EXPECT_THROW(bad([](ImageBuilderConfig& c) { c.depthTolerance = -0.1; }).validate(), Error);
  EXPECT_EQ(parseEnum<GeometricCheck>("homography", "--check", "check"), GeometricCheck::kHomography);
  EXPECT_EQ(parseEnum<GeometricCheck>(enumName(GeometricCheck::kDepth), "--check", "check"), GeometricCheck::kDepth);
  EXPECT_THROW(parseEnum<GeometricCheck>("sift", "--check", "check"), Error);
  // The recorded parameters are the declared fields, the check by name.
  const io::Json recorded = ImageBuilderConfig{}.toJson();
  EXPECT_EQ(recorded.at("geometricCheck"), "depth");
  EXPECT_EQ(recorded.size(), 20u);
  EXPECT_FALSE(recorded.contains("threads"));
  const world::House h = twoRooms();
  const world::Scene scene = world::buildScene(h);
  EXPECT_THROW(buildSceneFromImages(h, scene.connectivity,
                                    bad([](ImageBuilderConfig& c) { c.minInliers = 2; }),
                                    fixedType()),
               Error);
  // The grid of a sweep must not be empty.
  SweepGrid empty;
  empty.ratio.clear();
  EXPECT_THROW(sweepThresholds("/nonexistent", {"x"}, ImageBuilderConfig{}, empty), Error);
  EXPECT_THROW(sweepThresholds("/nonexistent", {}, ImageBuilderConfig{}), Error);
}

// The whole pipeline on generated houses: a small sweep on two houses chooses thresholds from
// its grid, the builder with them on four other houses scores above seeded floors, and the
// match evidence separates same-room from other-room pairs.
TEST(ImageKnowledgeFiles, SweepBuildAndScoreOnGeneratedHouses) {
  test::TempDir dir;
  test::generateSmallWorld(dir.path() / "w", 6, 21);
  const auto root = dir.path() / "w";
  const std::vector<std::string> scans = io::loadScanList(io::DatasetPaths::open(root).scanList());
  ASSERT_EQ(scans.size(), 6u);
  SweepGrid grid;
  grid.minMatchesSameRoom = {100, 300};
  grid.ratio = {0.9};
  grid.minSeparationM = {2.0};
  grid.matchMembers = {false};
  grid.closeM = {4.0};
  grid.memberEdges = {true};
  std::vector<SweepPoint> points;
  const ImageBuilderConfig chosen =
      sweepThresholds(root, {scans[0], scans[1]}, testConfig(), grid, &points);
  ASSERT_EQ(points.size(), 2u);
  const auto best = std::max_element(points.begin(), points.end(), [](auto& a, auto& b) {
    return a.objective < b.objective;
  });
  EXPECT_EQ(chosen.minMatchesSameRoom, best->config.minMatchesSameRoom);
  const KnowledgeSet set = buildFromImages(root, chosen, fixedType(), {scans.begin() + 2, scans.end()});
  ASSERT_EQ(set.scans.size(), 4u);
  EXPECT_EQ(set.source, "images");
  EXPECT_EQ(set.parameters.at("minMatchesSameRoom").get<int32_t>(), chosen.minMatchesSameRoom);
  EXPECT_EQ(set.parameters.at("geometricCheck").get<std::string>(), "depth");
  const KnowledgeScore s = scoreKnowledgeSet(set, root);
  std::printf("4 houses: recall %.3f one-per-room %.3f adjacency F1 %.3f\n", s.roomRecall,
              s.onePerRoomPrecision, s.adjacencyF1);
  EXPECT_GT(s.rooms, 6);
  EXPECT_GE(s.roomRecall, 0.7);
  EXPECT_GE(s.onePerRoomPrecision, 0.6);
  EXPECT_GE(s.adjacencyF1, 0.5);
  MatchEvidence e = collectMatchEvidence(root, {scans[2]}, chosen);
  ASSERT_FALSE(e.sameRoom.empty());
  ASSERT_FALSE(e.otherRoom.empty());
  std::sort(e.sameRoom.begin(), e.sameRoom.end());
  std::sort(e.otherRoom.begin(), e.otherRoom.end());
  EXPECT_GT(e.sameRoom[e.sameRoom.size() / 2], 2 * e.otherRoom[e.otherRoom.size() / 2]);
}

}  // namespace
}  // namespace winnav::knowledge
