#include <cmath>

#include "TestUtil.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/eval/Submission.h"
#include "winnav/eval/TaskData.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/sim/EpisodeSet.h"
#include "winnav/sim/ObjectIndex.h"

namespace winnav::eval {
namespace {

using test::errorMessage;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

// Same layout as in test_metrics: A(0,0) B(0,3) C(0,6) E(0,9) D(4,3);
// edges A-B, B-C, C-E, A-D, D-C.
graph::GraphSet metricGraphs() {
  std::vector<graph::NavGraph> graphs;
  graphs.push_back(graph::NavGraph::build(test::makeScan(
      "metric", {{"A", 0, 0, 0}, {"B", 0, 3, 0}, {"C", 0, 6, 0}, {"E", 0, 9, 0}, {"D", 4, 3, 0}},
      {{0, 1}, {1, 2}, {2, 3}, {0, 4}, {4, 2}})));
  return graph::GraphSet::fromGraphs(std::move(graphs));
}

io::EpisodeRecord record(int64_t pathId, std::vector<std::string> path, size_t instructions,
                         std::optional<int64_t> objId = std::nullopt) {
  io::EpisodeRecord r;
  r.pathId = pathId;
  r.id = objId ? std::to_string(pathId) + "_" + std::to_string(*objId) : std::to_string(pathId);
  r.scan = "metric";
  r.path = std::move(path);
  r.objId = objId;
  for (size_t k = 0; k < instructions; ++k) r.instructions.push_back("instr");
  return r;
}

Prediction pred(const std::string& id, std::vector<std::string> vps,
                std::optional<int64_t> obj = std::nullopt) {
  Prediction p;
  p.instrId = id;
  double h = 0.25;
  for (auto& v : vps) p.trajectory.push_back({v, h += 0.5, -0.5});
  p.predObjId = obj;
  return p;
}

class SubmissionTest : public ::testing::Test {
 protected:
  graph::GraphSet graphs = metricGraphs();
  // 7: A B C (2 instructions); 8: A D C (1 instruction).
  sim::EpisodeSet r2r =
      sim::EpisodeSet::resolve({record(7, {"A", "B", "C"}, 2), record(8, {"A", "D", "C"}, 1)},
                               io::Task::kR2R, "r2r.json", graphs);
  sim::EpisodeSet reverie = sim::EpisodeSet::resolve({record(7, {"A", "B", "C"}, 1, 42)},
                                                     io::Task::kReverie, "rev.json", graphs);

  std::vector<Prediction> valid() const {
    return {pred("7_0", {"A", "B", "C"}), pred("7_1", {"A", "A", "B", "B"}),
            pred("8_0", {"A", "D", "C", "E"})};
  }
};

TEST_F(SubmissionTest, ValidSubmissionPasses) {
  EXPECT_NO_THROW(validateSubmission(valid(), r2r, graphs, "sub"));
  // Order does not matter.
  auto shuffled = valid();
  std::swap(shuffled[0], shuffled[2]);
  EXPECT_NO_THROW(validateSubmission(shuffled, r2r, graphs, "sub"));
}

TEST_F(SubmissionTest, WrongStart) {
  auto p = valid();
  p[1] = pred("7_1", {"B", "C"});
  EXPECT_THAT(errorMessage([&] { validateSubmission(p, r2r, graphs, "sub.json"); }),
              AllOf(HasSubstr("sub.json"), HasSubstr("entry 1"), HasSubstr("'7_1'"),
                    HasSubstr("trajectory[0]"), HasSubstr("'B'"), HasSubstr("'A'")));
}

TEST_F(SubmissionTest, MoveThatIsNotAnEdge) {
  auto p = valid();
  p[2] = pred("8_0", {"A", "D", "C", "A"});  // C-A is 6 m but not an edge
  EXPECT_THAT(errorMessage([&] { validateSubmission(p, r2r, graphs, "sub.json"); }),
              AllOf(HasSubstr("entry 2"), HasSubstr("'8_0'"), HasSubstr("trajectory[3]"),
                    HasSubstr("from 'C' to 'A'"), HasSubstr("'metric'")));
}

TEST_F(SubmissionTest, UnknownViewpoint) {
  auto p = valid();
  p[0] = pred("7_0", {"A", "Q"});
  EXPECT_THAT(errorMessage([&] { validateSubmission(p, r2r, graphs, "sub.json"); }),
              AllOf(HasSubstr("entry 0"), HasSubstr("trajectory[1]"), HasSubstr("'Q'")));
}

TEST_F(SubmissionTest, EmptyTrajectory) {
  auto p = valid();
  p[0].trajectory.clear();
  EXPECT_THAT(errorMessage([&] { validateSubmission(p, r2r, graphs, "sub.json"); }),
              AllOf(HasSubstr("entry 0"), HasSubstr("'trajectory' is empty")));
}

TEST_F(SubmissionTest, UnknownInstrId) {
  auto p = valid();
  p.push_back(pred("9_0", {"A"}));
  EXPECT_THAT(errorMessage([&] { validateSubmission(p, r2r, graphs, "sub.json"); }),
              AllOf(HasSubstr("entry 3"), HasSubstr("'9_0'"), HasSubstr("not in the split")));
}

TEST_F(SubmissionTest, DuplicateInstrId) {
  auto p = valid();
  p.push_back(pred("7_0", {"A"}));
  EXPECT_THAT(errorMessage([&] { validateSubmission(p, r2r, graphs, "sub.json"); }),
              AllOf(HasSubstr("entry 3"), HasSubstr("'7_0'"), HasSubstr("twice")));
}

TEST_F(SubmissionTest, MissingInstruction) {
  auto p = valid();
  p.erase(p.begin() + 1);
  EXPECT_THAT(errorMessage([&] { validateSubmission(p, r2r, graphs, "sub.json"); }),
              AllOf(HasSubstr("sub.json"), HasSubstr("'7_1'"), HasSubstr("no entry")));
}

TEST_F(SubmissionTest, ReverieNeedsPredObjId) {
  EXPECT_NO_THROW(validateSubmission({pred("7_42_0", {"A", "B"}, 42)}, reverie, graphs, "r"));
  EXPECT_THAT(errorMessage([&] {
                validateSubmission({pred("7_42_0", {"A", "B"})}, reverie, graphs, "r.json");
              }),
              AllOf(HasSubstr("r.json"), HasSubstr("entry 0"), HasSubstr("'7_42_0'"),
                    HasSubstr("predObjId")));
}

TEST_F(SubmissionTest, WriterRefusesInvalidAndLeavesNoFile) {
  test::TempDir tmp;
  const fs::path file = tmp.path() / "submit.json";
  auto p = valid();
  p[2] = pred("8_0", {"A", "C"});
  EXPECT_THAT(errorMessage([&] { writeSubmission(file, p, r2r, graphs); }),
              AllOf(HasSubstr("submit.json"), HasSubstr("not written"), HasSubstr("'8_0'")));
  EXPECT_FALSE(fs::exists(file));
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  EXPECT_TRUE(fs::is_empty(tmp.path()));
}

TEST_F(SubmissionTest, WriteReadRoundTrip) {
  test::TempDir tmp;
  const fs::path file = tmp.path() / "submit.json";
  const auto p = valid();
  writeSubmission(file, p, r2r, graphs);
  ASSERT_TRUE(fs::exists(file));
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  const auto back = readSubmission(file);
  ASSERT_EQ(back.size(), p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(back[i].instrId, p[i].instrId);
    EXPECT_FALSE(back[i].predObjId.has_value());
    ASSERT_EQ(back[i].trajectory.size(), p[i].trajectory.size());
    for (size_t k = 0; k < p[i].trajectory.size(); ++k) {
      EXPECT_EQ(back[i].trajectory[k].viewpoint, p[i].trajectory[k].viewpoint);
      EXPECT_DOUBLE_EQ(back[i].trajectory[k].headingRad, p[i].trajectory[k].headingRad);
      EXPECT_DOUBLE_EQ(back[i].trajectory[k].elevationRad, p[i].trajectory[k].elevationRad);
    }
  }
  // Overwriting an existing file works.
  writeSubmission(file, p, r2r, graphs);
  // REVERIE keeps predObjId.
  const fs::path rev = tmp.path() / "rev.json";
  writeSubmission(rev, {pred("7_42_0", {"A", "B", "C"}, 17)}, reverie, graphs);
  const auto revBack = readSubmission(rev);
  ASSERT_EQ(revBack.size(), 1u);
  EXPECT_EQ(revBack[0].predObjId, std::optional<int64_t>(17));
}

TEST_F(SubmissionTest, ReaderRejectsMalformedFiles) {
  test::TempDir tmp;
  const fs::path file = tmp.path() / "bad.json";
  test::writeText(file, R"([{"instr_id": "7_0", "trajectory": [["A", 0, 0], ["B", 0]]}])");
  EXPECT_THAT(errorMessage([&] { readSubmission(file); }),
              AllOf(HasSubstr("bad.json"), HasSubstr("entry 0"), HasSubstr("field 'trajectory'[1]"),
                    HasSubstr("expected 3 elements")));
  test::writeText(file, R"([{"trajectory": []}])");
  EXPECT_THAT(errorMessage([&] { readSubmission(file); }),
              AllOf(HasSubstr("entry 0"), HasSubstr("missing field 'instr_id'")));
  test::writeText(file, R"([{"instr_id": "7_0", "trajectory": [["A", 0, 0]], "predObjId": "x"}])");
  EXPECT_THAT(errorMessage([&] { readSubmission(file); }), HasSubstr("field 'predObjId'"));
  test::writeText(file, R"([{"instr_id": "7_0", "trajectory": [[5, 0, 0]]}])");
  EXPECT_THAT(errorMessage([&] { readSubmission(file); }),
              AllOf(HasSubstr("field 'trajectory'[0][0]"), HasSubstr("expected a string")));
  test::writeText(file, R"([{"instr_id": "7_0", "trajectory": [["A", 0, 0)");
  EXPECT_THAT(errorMessage([&] { readSubmission(file); }), HasSubstr("not valid JSON"));
}

TEST_F(SubmissionTest, PredictionConversions) {
  const auto& g = graphs.graph(0);
  const std::vector<sim::TrajectoryPoint> traj{{0, 0.5f, 0.f}, {1, 1.0f, -0.5f}};
  const Prediction p = toPrediction(r2r[0], g, traj, 5);
  EXPECT_EQ(p.instrId, "7_0");
  ASSERT_EQ(p.trajectory.size(), 2u);
  EXPECT_EQ(p.trajectory[1].viewpoint, "B");
  EXPECT_DOUBLE_EQ(p.trajectory[1].headingRad, 1.0);
  EXPECT_DOUBLE_EQ(p.trajectory[1].elevationRad, -0.5);
  EXPECT_EQ(p.predObjId, std::optional<int64_t>(5));
  EXPECT_THAT(predictedNodes(pred("x", {"A", "D", "C"}), g), ElementsAre(0, 4, 2));
  EXPECT_THROW(predictedNodes(pred("x", {"A", "Z"}), g), Error);
}

double value(const std::vector<std::pair<std::string, double>>& summary, const std::string& key) {
  for (const auto& [k, v] : summary) {
    if (k == key) return v;
  }
  ADD_FAILURE() << "no key " << key;
  return NAN;
}

TEST_F(SubmissionTest, EvaluateMeansTimesHundred) {
  const EvalReport report = evaluate(r2r, graphs, valid(), nullptr, "sub");
  ASSERT_EQ(report.episodes.size(), 3u);
  EXPECT_EQ(report.episodes[1].instrId, "7_1");
  const auto summary = report.summary();
  std::vector<std::string> keys;
  for (const auto& kv : summary) keys.push_back(kv.first);
  EXPECT_THAT(keys, ElementsAre("tl", "ne", "sr", "osr", "spl", "ndtw", "sdtw", "cls"));
  // 7_0: A B C, perfect (TL 6). 7_1: stays then B: NE 3 → fail, TL 3. 8_0: A D C E vs
  // reference A D C: TL 13, NE 3 → fail, OSR 1.
  EXPECT_NEAR(value(summary, "tl"), (6 + 3 + 13) / 3.0, 1e-9);
  EXPECT_NEAR(value(summary, "ne"), (0 + 3 + 3) / 3.0, 1e-9);
  EXPECT_NEAR(value(summary, "sr"), 100.0 / 3, 1e-9);
  EXPECT_NEAR(value(summary, "osr"), 200.0 / 3, 1e-9);
  EXPECT_NEAR(value(summary, "spl"), 100.0 / 3, 1e-9);
  const auto per = EvalReport::values(io::Task::kR2R, report.episodes[0]);
  EXPECT_EQ(per[2].first, "sr");
  EXPECT_DOUBLE_EQ(per[2].second, 100);
  EXPECT_DOUBLE_EQ(per[0].second, 6);  // tl in metres, not ×100
}

TEST_F(SubmissionTest, EvaluateRejectsInvalidAndUnscorable) {
  auto p = valid();
  p.pop_back();
  EXPECT_THAT(errorMessage([&] { evaluate(r2r, graphs, p, nullptr, "label"); }),
              AllOf(HasSubstr("label"), HasSubstr("'8_0'")));
  const sim::EpisodeSet test =
      sim::EpisodeSet::resolve({record(3, {"A"}, 1)}, io::Task::kR2R, "test.json", graphs);
  EXPECT_THAT(errorMessage([&] { evaluate(test, graphs, {pred("3_0", {"A"})}, nullptr, "t"); }),
              HasSubstr("no reference"));
  EXPECT_THAT(
      errorMessage([&] { evaluate(reverie, graphs, {pred("7_42_0", {"A"}, 1)}, nullptr, "r"); }),
      HasSubstr("object index"));
}

TEST_F(SubmissionTest, EvaluateReverie) {
  std::vector<io::ViewpointObjects> recs(1);
  recs[0].scan = "metric";
  recs[0].viewpoint = "E";
  recs[0].objects = {{42, "vase", {3}, {}}};
  const sim::ObjectIndex objects(graphs, recs);
  // Goal object 42 is visible only from E. The prediction walks A B C E (TL 9, L* = 6).
  const EvalReport report =
      evaluate(reverie, graphs, {pred("7_42_0", {"A", "B", "C", "E"}, 42)}, &objects, "r");
  const auto summary = report.summary();
  std::vector<std::string> keys;
  for (const auto& kv : summary) keys.push_back(kv.first);
  EXPECT_THAT(keys, ElementsAre("sr", "osr", "spl", "rgs", "rgspl", "tl"));
  EXPECT_DOUBLE_EQ(value(summary, "sr"), 100);
  EXPECT_NEAR(value(summary, "spl"), 100 * 6.0 / 9.0, 1e-9);
  EXPECT_DOUBLE_EQ(value(summary, "rgs"), 100);
  EXPECT_NEAR(value(summary, "rgspl"), 100 * 6.0 / 9.0, 1e-9);
  EXPECT_DOUBLE_EQ(value(summary, "tl"), 9);
  // Stopping at the reference goal C, which does not see the object: failure.
  const auto atC =
      evaluate(reverie, graphs, {pred("7_42_0", {"A", "B", "C"}, 41)}, &objects, "r").summary();
  EXPECT_DOUBLE_EQ(value(atC, "sr"), 0);
  EXPECT_DOUBLE_EQ(value(atC, "rgs"), 0);
}

TEST_F(SubmissionTest, EvaluateRefusesEpisodesThatCannotBeScored) {
  std::vector<io::ViewpointObjects> recs(1);
  recs[0].scan = "metric";
  recs[0].viewpoint = "E";
  recs[0].objects = {{42, "vase", {3}, {}}};
  const sim::ObjectIndex objects(graphs, recs);
  // A REVERIE item whose goal object no viewpoint sees: every prediction would fail silently.
  const sim::EpisodeSet unseen = sim::EpisodeSet::resolve({record(7, {"A", "B", "C"}, 1, 99)},
                                                          io::Task::kReverie, "rev.json", graphs);
  EXPECT_THAT(errorMessage([&] {
                evaluate(unseen, graphs, {pred("7_99_0", {"A"}, 99)}, &objects, "p.json");
              }),
              AllOf(HasSubstr("p.json"), HasSubstr("'7_99_0'"), HasSubstr("visible from no")));
  // A REVERIE item without objId: a predObjId of -1 must not score RGS 100.
  io::EpisodeRecord noObj = record(7, {"A", "B", "C"}, 1);
  noObj.id = "7_42";
  const sim::EpisodeSet missing =
      sim::EpisodeSet::resolve({noObj}, io::Task::kReverie, "rev.json", graphs);
  EXPECT_THAT(errorMessage([&] {
                evaluate(missing, graphs, {pred("7_42_0", {"A"}, -1)}, &objects, "p.json");
              }),
              HasSubstr("no goal objId"));
  // A split that mixes scorable and test-style (start only) episodes.
  const sim::EpisodeSet mixed = sim::EpisodeSet::resolve(
      {record(7, {"A", "B", "C"}, 1), record(8, {"A"}, 1)}, io::Task::kR2R, "r2r.json", graphs);
  EXPECT_THAT(errorMessage([&] {
                evaluate(mixed, graphs, {pred("7_0", {"A"}), pred("8_0", {"A"})}, nullptr, "p.json");
              }),
              AllOf(HasSubstr("'8_0'"), HasSubstr("no reference path")));
}

TEST(TaskDataFiles, LoadsCheckedInDatasetRoot) {
  const TaskData r2r = TaskData::load(test::dataDir() / "good", io::Task::kR2R, "val_seen");
  EXPECT_EQ(r2r.graphs.numScans(), 1);
  EXPECT_EQ(r2r.episodes.size(), 5u);
  ASSERT_NE(r2r.tables, nullptr);
  EXPECT_FALSE(r2r.objects.has_value());
  const TaskData rev = TaskData::load(test::dataDir() / "good", io::Task::kReverie, "val_seen");
  ASSERT_TRUE(rev.objects.has_value());
  const auto& g = rev.graphs.graph(0);
  EXPECT_THAT(rev.objects->goalNodes(0, 3), ElementsAre(*g.find("bbb"), *g.find("ccc")));
  EXPECT_THAT(rev.objects->goalNodes(0, 5), ElementsAre(*g.find("ccc")));
  EXPECT_TRUE(rev.objects->goalNodes(0, 4).empty());  // no visible view
  EXPECT_THROW(TaskData::load(test::dataDir() / "good", io::Task::kR2R, "train"), Error);
}

}  // namespace
}  // namespace winnav::eval
