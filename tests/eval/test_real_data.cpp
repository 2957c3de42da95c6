// Checks on the shared real data (../shared/data/mp3d); each test skips when it is absent.
#include <cmath>
#include <map>
#include <memory>

#include "TestUtil.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/eval/RoomStops.h"
#include "winnav/eval/TaskData.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/io/RoomLabels.h"

namespace winnav::eval {
namespace {

const char* kSplits[] = {"train", "val_seen", "val_unseen", "test"};

/// Loads each (task, split) once per test binary.
const TaskData& taskData(const std::filesystem::path& root, io::Task task,
                         const std::string& split) {
  static std::map<std::pair<int, std::string>, std::unique_ptr<TaskData>> cache;
  auto& slot = cache[{static_cast<int>(task), split}];
  if (!slot) slot = std::make_unique<TaskData>(TaskData::load(root, task, split));
  return *slot;
}

TEST(RealDataSplits, AllR2RSplitsLoad) {
  WINNAV_REQUIRE_REAL_DATA(root);
  const std::map<std::string, std::pair<size_t, size_t>> expected{{"train", {4675, 14039}},
                                                                  {"val_seen", {340, 1021}},
                                                                  {"val_unseen", {783, 2349}},
                                                                  {"test", {1391, 4173}}};
  for (const char* split : kSplits) {
    const TaskData& d = taskData(root, io::Task::kR2R, split);
    EXPECT_EQ(d.episodes.records().size(), expected.at(split).first) << split;
    EXPECT_EQ(d.episodes.size(), expected.at(split).second) << split;
    EXPECT_EQ(d.episodes[0].hasReference(), std::string(split) != "test") << split;
  }
  EXPECT_EQ(taskData(root, io::Task::kR2R, "train").graphs.numScans(), 61);
  EXPECT_EQ(taskData(root, io::Task::kR2R, "val_unseen").graphs.numScans(), 11);
  EXPECT_EQ(taskData(root, io::Task::kR2R, "test").graphs.numScans(), 18);
}

TEST(RealDataSplits, AllReverieSplitsLoad) {
  WINNAV_REQUIRE_REAL_DATA(root);
  const std::map<std::string, std::pair<size_t, size_t>> expected{{"train", {4071, 10290}},
                                                                  {"val_seen", {501, 1384}},
                                                                  {"val_unseen", {1292, 3433}},
                                                                  {"test", {2244, 6144}}};
  for (const char* split : kSplits) {
    const TaskData& d = taskData(root, io::Task::kReverie, split);
    size_t instructions = 0;
    for (const auto& r : d.episodes.records()) instructions += r.instructions.size();
    EXPECT_EQ(d.episodes.records().size(), expected.at(split).first) << split;
    EXPECT_EQ(instructions, expected.at(split).second) << split;
    EXPECT_EQ(d.episodes.size(), instructions) << split;
    ASSERT_TRUE(d.objects.has_value()) << split;
    EXPECT_EQ(d.episodes[0].hasReference(), std::string(split) != "test") << split;
  }
  for (const char* split : {"val_seen", "val_unseen"}) {
    const TaskData& d = taskData(root, io::Task::kReverie, split);
    EXPECT_EQ(d.episodes.size(), expected.at(split).second);
    ASSERT_TRUE(d.objects.has_value());
    // The goal object is visible from the last path viewpoint in almost every item.
    size_t visible = 0;
    for (size_t i = 0; i < d.episodes.size(); ++i) {
      const auto& ep = d.episodes[i];
      const auto& goals = d.objects->goalNodes(ep.scanIndex, *ep.objId);
      visible += std::binary_search(goals.begin(), goals.end(), ep.goal);
    }
    EXPECT_GE(static_cast<double>(visible), 0.99 * static_cast<double>(d.episodes.size())) << split;
  }
}

TEST(RealDataGraphs, AllScansLoad) {
  WINNAV_REQUIRE_REAL_DATA(root);
  const auto paths = io::DatasetPaths::open(root);
  const graph::GraphSet graphs = graph::GraphSet::load(paths);
  EXPECT_EQ(graphs.numScans(), 90);
  EXPECT_EQ(graphs.numNodes(), 10567);
  EXPECT_EQ(graphs.numEdges(), 21468);
  int32_t smallest = 1 << 30, largest = 0;
  for (int32_t s = 0; s < graphs.numScans(); ++s) {
    smallest = std::min(smallest, graphs.graph(s).numNodes());
    largest = std::max(largest, graphs.graph(s).numNodes());
  }
  EXPECT_EQ(smallest, 8);
  EXPECT_EQ(largest, 348);
  const auto& g = graphs.graph(graphs.require("gZ6f7yhEvPG"));
  EXPECT_EQ(g.numNodes(), 8);
  for (graph::NodeId a = 0; a < g.numNodes(); ++a) {
    for (graph::NodeId b = 0; b < g.numNodes(); ++b) {
      EXPECT_DOUBLE_EQ(g.distanceM(a, b), g.distanceM(b, a));
    }
  }
}

TEST(RealDataEpisodes, DistanceFieldIsTheShortestPath) {
  WINNAV_REQUIRE_REAL_DATA(root);
  size_t total = 0, agree = 0;
  for (const char* split : {"train", "val_seen", "val_unseen"}) {
    const TaskData& d = taskData(root, io::Task::kR2R, split);
    // resolve() already checked that every step is an edge; check that here once more.
    for (const auto& rec : d.episodes.records()) {
      const auto& g = d.graphs.graph(d.graphs.require(rec.scan));
      const auto start = *g.find(rec.path.front());
      const auto goal = *g.find(rec.path.back());
      for (size_t k = 1; k < rec.path.size(); ++k) {
        ASSERT_TRUE(g.isEdge(*g.find(rec.path[k - 1]), *g.find(rec.path[k]))) << rec.id;
      }
      ASSERT_TRUE(rec.distanceM.has_value()) << rec.id;
      const double shortest = g.distanceM(start, goal);
      ++total;
      if (std::abs(shortest - *rec.distanceM) <= 0.005) {
        ++agree;
      } else {
        std::cout << "[ outlier  ] " << split << " scan " << rec.scan << " path_id " << rec.pathId
                  << " distance " << *rec.distanceM << " shortest " << shortest << "\n";
      }
    }
  }
  EXPECT_EQ(total, 5798u);
  EXPECT_GE(static_cast<double>(agree), 0.995 * static_cast<double>(total))
      << agree << " of " << total << " agree within 5 mm";
}

TEST(RealDataEpisodes, SplitScanSetsAreDisjoint) {
  WINNAV_REQUIRE_REAL_DATA(root);
  const auto train = taskData(root, io::Task::kR2R, "train")
                         .episodes.scans(taskData(root, io::Task::kR2R, "train").graphs);
  for (const char* split : {"val_unseen", "test"}) {
    const TaskData& d = taskData(root, io::Task::kR2R, split);
    for (const auto& scan : d.episodes.scans(d.graphs)) {
      EXPECT_EQ(std::find(train.begin(), train.end(), scan), train.end()) << split << " " << scan;
    }
  }
}

TEST(RealDataObjects, BBoxAndObjectPositionsOfSmallScans) {
  WINNAV_REQUIRE_REAL_DATA(root);
  const auto paths = io::DatasetPaths::open(root);
  const auto objs = io::loadBBoxDir(paths.bboxDir(), {"gZ6f7yhEvPG", "YmJkqBEsHnH"});
  EXPECT_EQ(objs.size(), 8u + 11u);  // one file per included viewpoint
  for (const auto& vp : objs) {
    for (const auto& o : vp.objects) EXPECT_EQ(o.visibleViews.size(), o.boxesPx.size());
  }
  const auto positions = io::loadObjectPositions(paths.objectPositions());
  EXPECT_EQ(positions.size(), 90u);
  size_t count = 0;
  for (const auto& [scan, objects] : positions) count += objects.size();
  EXPECT_EQ(count, 52462u);
}

TEST(RealDataRooms, EveryIncludedViewpointHasALabel) {
  WINNAV_REQUIRE_REAL_DATA(root);
  const auto paths = io::DatasetPaths::open(root);
  const auto labels = io::loadRoomLabels(paths.roomLabels());
  EXPECT_EQ(labels.scans.size(), 90u);
  size_t viewpoints = 0;
  for (const auto& [scan, vps] : labels.scans) viewpoints += vps.size();
  EXPECT_EQ(viewpoints, 10800u);
  const auto graphs = graph::GraphSet::load(paths, {"gZ6f7yhEvPG", "8194nk5LbLH"});
  for (int32_t s = 0; s < graphs.numScans(); ++s) {
    const auto& g = graphs.graph(s);
    for (graph::NodeId n = 0; n < g.numNodes(); ++n) {
      const auto* label = labels.find(g.scan(), g.viewpointId(n));
      ASSERT_NE(label, nullptr) << g.scan() << " " << g.viewpointId(n);
      EXPECT_EQ(labels.codes[static_cast<size_t>(label->labelIndex)], label->code);
    }
  }
}

// Stopping on the reference goal is always in its room and a success; stopping at the start is
// never a REVERIE success, and it is in the goal's room exactly where the labels put the start
// and the goal in one region. A mix of the two adds up, and a report of another split is refused.
TEST(RoomStops, ReverieStopsAtTheGoalAndAtTheStart) {
  WINNAV_REQUIRE_REAL_DATA(root);
  const TaskData& d = taskData(root, io::Task::kReverie, "val_unseen");
  const io::RoomLabels labels = io::loadRoomLabels(io::DatasetPaths::open(root).roomLabels());
  std::vector<Prediction> atGoal, atStart, mixed;
  int64_t startInGoalRoom = 0, labelled = 0, mixedInRoom = 0;
  for (size_t i = 0; i < d.episodes.size(); ++i) {
    const sim::Episode& e = d.episodes.episodes()[i];
    const graph::NavGraph& g = d.graphs.graph(e.scanIndex);
    Prediction goal{e.instrId, {}, e.objId}, start{e.instrId, {}, e.objId};
    for (const graph::NodeId n : e.path) goal.trajectory.push_back({g.viewpointId(n), 0, 0});
    start.trajectory.push_back({g.viewpointId(e.start), 0, 0});
    const io::RoomLabel* a = labels.find(g.scan(), g.viewpointId(e.start));
    const io::RoomLabel* b = labels.find(g.scan(), g.viewpointId(e.goal));
    const bool both = a && b && a->regionIndex >= 0 && b->regionIndex >= 0;
    labelled += both ? 1 : 0;
    startInGoalRoom += both && a->regionIndex == b->regionIndex ? 1 : 0;
    if (both) mixedInRoom += i % 2 == 0 ? 1 : (a->regionIndex == b->regionIndex ? 1 : 0);
    mixed.push_back(i % 2 == 0 ? goal : start);
    atGoal.push_back(std::move(goal));
    atStart.push_back(std::move(start));
  }
  const sim::ObjectIndex* objects = &*d.objects;
  const RoomStopSummary g = summariseRoomStops(evaluate(d.episodes, d.graphs, atGoal, objects, "goal"),
                                               d.episodes, d.graphs, atGoal, labels);
  EXPECT_GT(g.episodes, 3000);  // of 3433: a few goals have no region
  EXPECT_EQ(g.sameRoom, g.episodes);
  EXPECT_EQ(g.sameType, g.episodes);
  EXPECT_DOUBLE_EQ(g.successInRoom, 100.0);
  const RoomStopSummary s = summariseRoomStops(evaluate(d.episodes, d.graphs, atStart, objects, "start"),
                                               d.episodes, d.graphs, atStart, labels);
  EXPECT_EQ(s.episodes, labelled);
  EXPECT_EQ(s.sameRoom, startInGoalRoom);
  EXPECT_GT(s.sameRoom, 0);
  EXPECT_LT(s.sameRoom, s.episodes / 4);
  EXPECT_GE(s.sameType, s.sameRoom);
  EXPECT_DOUBLE_EQ(s.successInRoom, 0.0);  // no REVERIE start sees its goal object
  EXPECT_DOUBLE_EQ(s.successElsewhere, 0.0);
  const EvalReport m = evaluate(d.episodes, d.graphs, mixed, objects, "mixed");
  EXPECT_EQ(summariseRoomStops(m, d.episodes, d.graphs, mixed, labels).sameRoom, mixedInRoom);
  const TaskData& seen = taskData(root, io::Task::kReverie, "val_seen");
  EXPECT_THAT(test::errorMessage([&] { summariseRoomStops(m, seen.episodes, seen.graphs, mixed, labels); }),
              ::testing::HasSubstr("room stops: the report has 3433 episodes"));
}

}  // namespace
}  // namespace winnav::eval
