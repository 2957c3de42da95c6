// Image-based Locality Knowledge (paper III-C): on a hand-built two-room house the ORB builder
// finds one summary viewpoint per room and their door; it is deterministic; the scoring
// against labels gives hand-computed numbers; bad configs throw.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "../world/HouseFixtures.h"
#include "winnav/core/Error.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/knowledge/ImageKnowledge.h"
#include "winnav/world/SceneGraph.h"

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

// Candidates 2 m apart with same-room evidence chained through a room's members: ORB finds
// few verified matches between panoramas 3 m apart in one room, so the sweep's defaults
// (minSeparationM 3 m, summaries only) leave 4 summaries in this house.
ImageBuilderConfig testConfig() {
  ImageBuilderConfig c;
  c.minSeparationM = 2.0;
  c.minMatchesSameRoom = 15;
  c.matchMembers = true;
  c.threads = 2;
  return c;
}

TEST(ImageKnowledge, TwoRoomHouseGivesTwoRoomsAndTheirDoor) {
  const Built b = buildTwoRooms(testConfig());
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
  for (size_t i = 0; i < cands.size(); ++i) {
    for (size_t j = i + 1; j < cands.size(); ++j) {
      const auto& a = scene.viewpoints[cands[i]];
      const auto& b = scene.viewpoints[cands[j]];
      EXPECT_GE(std::hypot(a.x - b.x, a.y - b.y), 3.0);
    }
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

}  // namespace
}  // namespace winnav::knowledge
