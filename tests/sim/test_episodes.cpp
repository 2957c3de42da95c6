#include "TestUtil.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/sim/EpisodeSet.h"
#include "winnav/sim/ObjectIndex.h"

namespace winnav::sim {
namespace {

using test::errorMessage;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

graph::GraphSet tinyGraphs() {
  std::vector<graph::NavGraph> graphs;
  graphs.push_back(graph::NavGraph::build(test::makeScan(
      "tiny", {{"aaa", 0, 0, 1.5}, {"bbb", 0, 2, 1.5}, {"ccc", 3, 6, 1.5}, {"ddd", 9, 9, 0, false}},
      {{0, 1}, {1, 2}, {2, 3}})));
  graphs.push_back(graph::NavGraph::build(
      test::makeScan("other", {{"x0", 0, 0, 0}, {"x1", 1, 0, 0}}, {{0, 1}})));
  return graph::GraphSet::fromGraphs(std::move(graphs));
}

io::EpisodeRecord record(const std::string& scan, int64_t pathId, std::vector<std::string> path,
                         size_t instructions = 2) {
  io::EpisodeRecord r;
  r.id = std::to_string(pathId);
  r.pathId = pathId;
  r.scan = scan;
  r.path = std::move(path);
  r.headingRad = 0.5;
  for (size_t k = 0; k < instructions; ++k) r.instructions.push_back("go " + std::to_string(k));
  return r;
}

TEST(EpisodeSet, ResolvesOneEpisodePerInstruction) {
  const auto graphs = tinyGraphs();
  std::vector<io::EpisodeRecord> recs{record("tiny", 7, {"aaa", "bbb", "ccc"}, 3),
                                      record("other", 9, {"x1", "x0"}, 1),
                                      record("tiny", 11, {"bbb"}, 2)};
  const EpisodeSet set = EpisodeSet::resolve(recs, io::Task::kR2R, "f.json", graphs);
  ASSERT_EQ(set.size(), 6u);
  EXPECT_EQ(set.task(), io::Task::kR2R);
  EXPECT_EQ(set[0].instrId, "7_0");
  EXPECT_EQ(set[2].instrId, "7_2");
  EXPECT_EQ(set[2].instruction, 2);
  EXPECT_EQ(set[2].record, 0);
  EXPECT_THAT(set[0].path, ElementsAre(0, 1, 2));
  EXPECT_EQ(set[0].start, 0);
  EXPECT_EQ(set[0].goal, 2);
  EXPECT_TRUE(set[0].hasReference());
  EXPECT_DOUBLE_EQ(set[0].headingRad, 0.5);
  EXPECT_EQ(set[3].scanIndex, 1);
  EXPECT_EQ(set[3].start, 1);
  EXPECT_EQ(set[3].goal, 0);
  // A path of one viewpoint is a test episode: no goal.
  EXPECT_FALSE(set[4].hasReference());
  EXPECT_EQ(set[4].start, 1);
  EXPECT_EQ(*set.find("9_0"), 3u);
  EXPECT_FALSE(set.find("9_1").has_value());
  EXPECT_THAT(set.scans(graphs), ElementsAre("tiny", "other"));
  EXPECT_EQ(set.records().size(), 3u);
}

TEST(EpisodeSet, UnknownScan) {
  const auto graphs = tinyGraphs();
  EXPECT_THAT(errorMessage([&] {
                EpisodeSet::resolve({record("tiny", 1, {"aaa"}), record("nowhere", 2, {"aaa"})},
                                    io::Task::kR2R, "R2R_x.json", graphs);
              }),
              AllOf(HasSubstr("R2R_x.json"), HasSubstr("entry 1"), HasSubstr("field 'scan'"),
                    HasSubstr("'nowhere'")));
}

TEST(EpisodeSet, UnknownViewpoint) {
  const auto graphs = tinyGraphs();
  EXPECT_THAT(errorMessage([&] {
                EpisodeSet::resolve({record("tiny", 1, {"aaa", "bbb", "zzz"})}, io::Task::kR2R,
                                    "R2R_x.json", graphs);
              }),
              AllOf(HasSubstr("R2R_x.json"), HasSubstr("entry 0"), HasSubstr("field 'path'[2]"),
                    HasSubstr("'zzz'"), HasSubstr("'tiny'")));
  // An excluded viewpoint is not a node either.
  EXPECT_THAT(errorMessage([&] {
                EpisodeSet::resolve({record("tiny", 1, {"ccc", "ddd"})}, io::Task::kR2R,
                                    "R2R_x.json", graphs);
              }),
              AllOf(HasSubstr("field 'path'[1]"), HasSubstr("'ddd'")));
}

TEST(EpisodeSet, StepThatIsNotAnEdge) {
  const auto graphs = tinyGraphs();
  EXPECT_THAT(errorMessage([&] {
                EpisodeSet::resolve(
                    {record("tiny", 1, {"aaa", "bbb"}), record("tiny", 2, {"aaa", "ccc"})},
                    io::Task::kR2R, "R2R_x.json", graphs);
              }),
              AllOf(HasSubstr("R2R_x.json"), HasSubstr("entry 1"), HasSubstr("field 'path'[1]"),
                    HasSubstr("'aaa' -> 'ccc'"), HasSubstr("not a navigable edge")));
}

TEST(EpisodeSet, DuplicateInstructionId) {
  const auto graphs = tinyGraphs();
  EXPECT_THAT(errorMessage([&] {
                EpisodeSet::resolve({record("tiny", 1, {"aaa"}), record("tiny", 1, {"bbb"})},
                                    io::Task::kR2R, "R2R_x.json", graphs);
              }),
              AllOf(HasSubstr("entry 1"), HasSubstr("'1_0'")));
}

TEST(EpisodeSetFiles, LoadsCheckedInDatasetRoot) {
  const auto paths = io::DatasetPaths::open(test::dataDir() / "good");
  const auto graphs = graph::GraphSet::load(paths);
  const EpisodeSet r2r = EpisodeSet::load(paths, io::Task::kR2R, "val_seen", graphs);
  EXPECT_EQ(r2r.size(), 5u);
  EXPECT_EQ(r2r[4].instrId, "8_1");
  EXPECT_THAT(r2r[4].path, ElementsAre(0, 1, 2));
  const EpisodeSet rev = EpisodeSet::load(paths, io::Task::kReverie, "val_seen", graphs);
  EXPECT_EQ(rev.size(), 3u);
  EXPECT_EQ(rev[2].instrId, "8_5_0");
  EXPECT_EQ(*rev[2].objId, 5);
}

TEST(ObjectIndex, GoalNodesAndVisibleObjects) {
  const auto graphs = tinyGraphs();
  std::vector<io::ViewpointObjects> recs(4);
  recs[0].scan = "tiny";
  recs[0].viewpoint = "ccc";
  recs[0].objects = {{5, "chair", {0, 1}, {}}, {3, "lamp", {35}, {}}, {8, "hidden", {}, {}}};
  recs[1].scan = "tiny";
  recs[1].viewpoint = "aaa";
  recs[1].objects = {{3, "lamp", {12}, {}}};
  recs[2].scan = "gone";  // unknown scan: skipped
  recs[2].viewpoint = "aaa";
  recs[2].objects = {{3, "lamp", {12}, {}}};
  recs[3].scan = "tiny";  // excluded viewpoint: skipped
  recs[3].viewpoint = "ddd";
  recs[3].objects = {{5, "chair", {0}, {}}};
  const ObjectIndex index(graphs, recs);
  EXPECT_THAT(index.goalNodes(0, 3), ElementsAre(0, 2));  // sorted
  EXPECT_THAT(index.goalNodes(0, 5), ElementsAre(2));
  EXPECT_TRUE(index.goalNodes(0, 8).empty());  // no visible view
  EXPECT_TRUE(index.goalNodes(0, 99).empty());
  EXPECT_TRUE(index.goalNodes(1, 3).empty());
  EXPECT_THAT(index.visibleObjects(0, 2), ElementsAre(5, 3));  // file order
  EXPECT_TRUE(index.visibleObjects(0, 1).empty());
}

TEST(ObjectIndex, EachSeenObjectKeepsItsLargestBoxAndTheBiggestIsFound) {
  const auto graphs = tinyGraphs();
  std::vector<io::ViewpointObjects> recs(1);
  recs[0].scan = "tiny";
  recs[0].viewpoint = "ccc";
  recs[0].objects = {{5, "chair", {0, 13}, {{{0, 0, 10, 10}}, {{5, 5, 40, 30}}}},
                     {3, "lamp", {35}, {{{1, 2, 30, 30}}}}};
  const ObjectIndex index(graphs, recs);
  const graph::NodeId c = *graphs.graph(0).find("ccc");
  const auto& seen = index.seenObjects(0, c);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].objId, 5);
  EXPECT_EQ(seen[0].view, 13);  // its larger box
  EXPECT_FLOAT_EQ(seen[0].boxPx[2], 40);
  EXPECT_EQ(seen[0].views, 2);
  EXPECT_DOUBLE_EQ(seen[0].area(), 40.0 * 30 / (640.0 * 480));
  EXPECT_EQ(index.biggestObject(0, c), 5);  // 1200 px against the lamp's 900
  const graph::NodeId a = *graphs.graph(0).find("aaa");
  EXPECT_EQ(index.biggestObject(0, a), -1);  // sees nothing
  EXPECT_TRUE(index.seenObjects(7, a).empty());
}

}  // namespace
}  // namespace winnav::sim
