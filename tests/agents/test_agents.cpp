#include <cmath>
#include <map>
#include <memory>

#include "TestUtil.h"
#include "winnav/agents/RuleAgents.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/eval/Submission.h"
#include "winnav/eval/TaskData.h"

namespace winnav::agents {
namespace {

using test::errorMessage;
using ::testing::HasSubstr;

double value(const std::vector<std::pair<std::string, double>>& summary, const std::string& key) {
  for (const auto& [k, v] : summary) {
    if (k == key) return v;
  }
  ADD_FAILURE() << "no key " << key;
  return NAN;
}

std::vector<std::pair<std::string, double>> score(const eval::TaskData& d, RuleAgent agent,
                                                  uint64_t seed = 1, int32_t batch = 64) {
  const auto preds = runRuleAgent(agent, d, seed, batch);
  EXPECT_EQ(preds.size(), d.episodes.size());
  return eval::evaluate(d.episodes, d.graphs, preds, d.objects ? &*d.objects : nullptr,
                        ruleAgentName(agent))
      .summary();
}

TEST(RuleAgents, Names) {
  EXPECT_EQ(parseRuleAgent("shortest"), RuleAgent::kShortest);
  EXPECT_EQ(parseRuleAgent("random"), RuleAgent::kRandom);
  EXPECT_EQ(parseRuleAgent("stop"), RuleAgent::kStop);
  EXPECT_STREQ(ruleAgentName(RuleAgent::kRandom), "random");
  EXPECT_THAT(errorMessage([] { parseRuleAgent("clever"); }), HasSubstr("'clever'"));
}

TEST(RuleAgentsIntegration, CheckedInDatasetRoot) {
  const auto r2r = eval::TaskData::load(test::dataDir() / "good", io::Task::kR2R, "val_seen");
  const auto best = score(r2r, RuleAgent::kShortest);
  EXPECT_DOUBLE_EQ(value(best, "sr"), 100);
  EXPECT_NEAR(value(best, "spl"), 100, 1e-9);
  EXPECT_NEAR(value(best, "ndtw"), 100, 1e-9);
  EXPECT_NEAR(value(best, "tl"), (3 * 2.0 + 2 * 7.0) / 5, 1e-9);
  const auto stop = score(r2r, RuleAgent::kStop);
  EXPECT_EQ(value(stop, "tl"), 0);
  // Path 7 (3 instructions) ends 2 m from the start: stopping there succeeds.
  EXPECT_DOUBLE_EQ(value(stop, "sr"), 60);
  const auto rev = eval::TaskData::load(test::dataDir() / "good", io::Task::kReverie, "val_seen");
  const auto revBest = score(rev, RuleAgent::kShortest);
  EXPECT_DOUBLE_EQ(value(revBest, "sr"), 100);
  EXPECT_DOUBLE_EQ(value(revBest, "rgs"), 100);
  EXPECT_NEAR(value(revBest, "spl"), 100, 1e-9);
}

TEST(RuleAgentsIntegration, RandomIsSeededAndIndependentOfBatchSize) {
  const auto d = eval::TaskData::load(test::dataDir() / "good", io::Task::kR2R, "val_seen");
  const auto a = runRuleAgent(RuleAgent::kRandom, d, 7, 64);
  const auto b = runRuleAgent(RuleAgent::kRandom, d, 7, 2);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].trajectory.size(), b[i].trajectory.size()) << i;
    for (size_t k = 0; k < a[i].trajectory.size(); ++k) {
      EXPECT_EQ(a[i].trajectory[k].viewpoint, b[i].trajectory[k].viewpoint);
    }
  }
  EXPECT_NO_THROW(eval::validateSubmission(a, d.episodes, d.graphs, "random"));
  EXPECT_THROW(runRuleAgent(RuleAgent::kShortest, d, 1, 0), Error);
}

// ---- real data ----

const eval::TaskData& realData(const std::filesystem::path& root, io::Task task,
                               const std::string& split) {
  static std::map<std::pair<int, std::string>, std::unique_ptr<eval::TaskData>> cache;
  auto& slot = cache[{static_cast<int>(task), split}];
  if (!slot) slot = std::make_unique<eval::TaskData>(eval::TaskData::load(root, task, split));
  return *slot;
}

TEST(RuleAgentsRealData, ShortestIsPerfectOnR2RValUnseen) {
  WINNAV_REQUIRE_REAL_DATA(root);
  const auto& d = realData(root, io::Task::kR2R, "val_unseen");
  const auto s = score(d, RuleAgent::kShortest);
  EXPECT_DOUBLE_EQ(value(s, "sr"), 100);
  EXPECT_NEAR(value(s, "spl"), 100, 1e-9);
  EXPECT_GE(value(s, "ndtw"), 99);
  EXPECT_DOUBLE_EQ(value(s, "ne"), 0);
  EXPECT_DOUBLE_EQ(value(s, "osr"), 100);
}

TEST(RuleAgentsRealData, ShortestIsPerfectOnReverieValUnseen) {
  WINNAV_REQUIRE_REAL_DATA(root);
  const auto& d = realData(root, io::Task::kReverie, "val_unseen");
  const auto s = score(d, RuleAgent::kShortest);
  EXPECT_DOUBLE_EQ(value(s, "sr"), 100);
  EXPECT_DOUBLE_EQ(value(s, "rgs"), 100);
  EXPECT_NEAR(value(s, "spl"), 100, 1e-9);
}

TEST(RuleAgentsRealData, ShortestReachesAGoalViewpointOnReverieValSeen) {
  // Three val_seen items end their reference path where the object is not visible; shortest
  // goes to the nearest viewpoint that sees it instead, so it still succeeds everywhere.
  WINNAV_REQUIRE_REAL_DATA(root);
  const auto& d = realData(root, io::Task::kReverie, "val_seen");
  const auto s = score(d, RuleAgent::kShortest);
  EXPECT_DOUBLE_EQ(value(s, "sr"), 100);
  EXPECT_DOUBLE_EQ(value(s, "rgs"), 100);
}

TEST(RuleAgentsRealData, RandomValidatesAndSplBelowSr) {
  WINNAV_REQUIRE_REAL_DATA(root);
  for (io::Task task : {io::Task::kR2R, io::Task::kReverie}) {
    const auto& d = realData(root, task, "val_unseen");
    const auto preds = runRuleAgent(RuleAgent::kRandom, d, 11);
    EXPECT_NO_THROW(eval::validateSubmission(preds, d.episodes, d.graphs, "random"));
    const auto s =
        eval::evaluate(d.episodes, d.graphs, preds, d.objects ? &*d.objects : nullptr, "random")
            .summary();
    EXPECT_LE(value(s, "spl"), value(s, "sr"));
    EXPECT_GT(value(s, "tl"), 0);
    EXPECT_LT(value(s, "sr"), 50);  // a random walk is far from the goal most of the time
  }
}

TEST(RuleAgentsRealData, StopHasZeroLength) {
  WINNAV_REQUIRE_REAL_DATA(root);
  for (io::Task task : {io::Task::kR2R, io::Task::kReverie}) {
    const auto& d = realData(root, task, "val_unseen");
    const auto s = score(d, RuleAgent::kStop);
    EXPECT_EQ(value(s, "tl"), 0);
    if (task == io::Task::kR2R) EXPECT_GT(value(s, "ne"), 3);
  }
}

TEST(RuleAgentsRealData, TestSplitRunsButCannotBeScored) {
  WINNAV_REQUIRE_REAL_DATA(root);
  const auto& d = realData(root, io::Task::kR2R, "test");
  EXPECT_THROW(runRuleAgent(RuleAgent::kShortest, d, 1), Error);
  const auto preds = runRuleAgent(RuleAgent::kRandom, d, 3);
  EXPECT_NO_THROW(eval::validateSubmission(preds, d.episodes, d.graphs, "test"));
  EXPECT_THAT(errorMessage([&] { eval::evaluate(d.episodes, d.graphs, preds, nullptr, "test"); }),
              HasSubstr("no reference"));
}

}  // namespace
}  // namespace winnav::agents
