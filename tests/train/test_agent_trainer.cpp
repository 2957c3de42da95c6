// Agent training on a small generated world with semantic features: a seeded tiny imitation run
// beats the random agent, a run resumed from its checkpoint repeats an uninterrupted one
// exactly (A2C sampling included), a WIN agent on the ground-truth map writes a valid
// submission with multi-hop moves expanded, and bad input is refused with the field named.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "../TestUtil.h"
#include "winnav/agents/RuleAgents.h"
#include "winnav/core/Error.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/eval/TaskData.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/features/SemanticSensor.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/JsonReader.h"
#include "winnav/text/Tokenizer.h"
#include "AgentLosses.h"
#include "winnav/train/AgentTrainer.h"
#include "winnav/train/LocalityTrainer.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::train {
namespace {
namespace fs = std::filesystem;

class AgentTrainerFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    world::WorldConfig c = world::WorldConfig::forHouses(4, 23);
    c.r2rPathsPerHouse = 16;
    c.reveriePerHouse = 1;
    world::generateWorld(root(), c);
    const auto store = features::buildSemanticFeatures(root(), features::SemanticConfig{});
    features::writeHdf5(*store, features());
    // A vocabulary of the world's own words, so the test needs no shared data.
    std::set<std::string> words;
    const io::DatasetPaths paths = io::DatasetPaths::open(root());
    for (const char* split : {"train", "val_seen", "val_unseen"}) {
      for (const io::EpisodeRecord& r : io::loadR2R(paths.episodes(io::Task::kR2R, split))) {
        for (const std::string& instr : r.instructions) {
          for (const std::string& w : text::basicTokenize(instr)) words.insert(w);
        }
      }
    }
    std::ofstream v(vocab());
    v << "[PAD]\n[UNK]\n[CLS]\n[SEP]\n";
    for (const std::string& w : words) v << w << "\n";
    v.close();
    LocalityTrainConfig lc;
    lc.epochs = 2;
    lc.mapChannels = 8;
    lc.decoderDim = 32;
    lc.hiddenDim = 32;
    trainLocalityPredictor(root(), features(), locality(), lc, false);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path root() { return dir_->path() / "w"; }
  static fs::path features() { return dir_->path() / "sem.hdf5"; }
  static fs::path vocab() { return dir_->path() / "vocab.txt"; }
  static fs::path locality() { return dir_->path() / "loc"; }
  static AgentTrainConfig tiny(const std::string& agent) {
    AgentTrainConfig c;
    c.agent = models::parseAgentKind(agent);
    c.features = features();
    c.vocab = vocab();
    c.locality = locality();
    c.iterations = 6;
    c.validateEvery = 3;
    c.maxEvalEpisodes = 12;
    c.seed = 5;
    return c;
  }
  static std::vector<io::Json> logLines(const fs::path& run) {
    std::ifstream in(run / "log.jsonl");
    std::vector<io::Json> out;
    for (std::string line; std::getline(in, line);) out.push_back(io::Json::parse(line));
    return out;
  }
  static test::TempDir* dir_;
};
test::TempDir* AgentTrainerFiles::dir_ = nullptr;

TEST_F(AgentTrainerFiles, TinyImitationRunBeatsTheRandomAgent) {
  AgentTrainConfig c = tiny("tdstp");
  c.iterations = 300;
  c.validateEvery = 150;
  c.maxEvalEpisodes = 24;
  c.lr = 1e-3;
  c.warmup = 30;
  const fs::path run = dir_->path() / "il";
  const AgentTrainReport r = trainAgent(root(), run, c, false);
  for (const char* f : {"config.json", "log.jsonl", "best.pt", "last.pt", "last.optim.pt", "last.json"}) {
    EXPECT_TRUE(fs::exists(run / f)) << f;
  }
  EXPECT_EQ(logLines(run).size(), 2u);
  const io::Json cfg = io::readJsonFile(run / "config.json");
  EXPECT_NE(cfg.at("selection").get<std::string>().find("val_unseen SPL"), std::string::npos);
  // The random walk on the same split, same metrics: the instructions it learnt from.
  const eval::TaskData data = eval::TaskData::load(root(), io::Task::kR2R, "train");
  const auto preds = agents::runRuleAgent(agents::RuleAgent::kRandom, data, 5);
  const double randomSr = eval::evaluate(data.episodes, data.graphs, preds, nullptr, "random").summary()[2].second;
  const AgentScores trained = scoreTrainedAgent(root(), run, "train");
  std::printf("tiny IL run: train SR %.1f (random %.1f); val_seen SR %.1f, val_unseen SR %.1f (%lld, %lld instructions)\n",
              trained.get("sr"), randomSr, r.valSeen.get("sr"), r.valUnseen.get("sr"),
              static_cast<long long>(r.valSeen.episodes), static_cast<long long>(r.valUnseen.episodes));
  EXPECT_GE(trained.get("sr"), randomSr + 20.0);
}

TEST_F(AgentTrainerFiles, ResumedRunRepeatsAnUninterruptedOne) {
  AgentTrainConfig c = tiny("tdstp");
  c.rlWeight = 1.0;  // the sampled A2C pass draws from the RNG too
  const fs::path whole = dir_->path() / "whole", parts = dir_->path() / "parts";
  trainAgent(root(), whole, c, false);
  AgentTrainConfig first = c;
  first.iterations = 3;
  trainAgent(root(), parts, first, false);
  // A kill while a checkpoint was being written leaves a temporary file behind; it is ignored.
  std::ofstream(parts / "last.pt.tmp") << "partial";
  AgentTrainConfig more = c;
  more.agent = models::AgentKind::kVlnBert;  // ignored: the run's own config.json wins
  const AgentTrainReport r = trainAgent(root(), parts, more, true);
  EXPECT_EQ(r.config.agent, models::AgentKind::kTdStp);
  EXPECT_EQ(r.config.iterations, 6);
  // The extended run's record says how long it trained.
  EXPECT_EQ(io::readJsonFile(parts / "config.json").at("train").at("iterations").get<int64_t>(), 6);
  const auto a = logLines(whole), b = logLines(parts);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].at("iteration"), b[i].at("iteration"));
    EXPECT_DOUBLE_EQ(a[i].at("loss").get<double>(), b[i].at("loss").get<double>()) << "validation " << i;
    EXPECT_DOUBLE_EQ(a[i].at("val_unseen").at("spl").get<double>(), b[i].at("val_unseen").at("spl").get<double>());
  }
  const io::Json last = io::readJsonFile(parts / "last.json");
  EXPECT_EQ(last.at("iteration").get<int64_t>(), 6);
  EXPECT_EQ(last.at("rng").at("next_iteration").get<int64_t>(), 7);
}

TEST_F(AgentTrainerFiles, WinAgentOnTheGroundTruthMapWritesAValidSubmission) {
  for (const char* agent : {"win-stp", "win-vlnbert"}) {
    AgentTrainConfig c = tiny(agent);
    c.map = MapSource::kGroundTruth;
    c.iterations = 3;
    c.rlWeight = 1.0;
    const fs::path run = dir_->path() / (std::string("win-") + agent);
    trainAgent(root(), run, c, false);
    for (const char* map : {"", "random", "random-dir", "predicted"}) {
      const auto preds =
          runTrainedAgent(root(), run, "val_unseen", *map ? std::optional(parseMapSource(map)) : std::nullopt);
      const eval::TaskData data = eval::TaskData::load(root(), io::Task::kR2R, "val_unseen");
      ASSERT_EQ(preds.size(), data.episodes.size());
      // Every consecutive pair of the trajectory is the same node or a graph edge.
      EXPECT_NO_THROW(eval::validateSubmission(preds, data.episodes, data.graphs, "preds")) << agent << " " << map;
      const fs::path file = run / "preds.json";
      eval::writeSubmission(file, preds, data.episodes, data.graphs);
      EXPECT_EQ(eval::readSubmission(file).size(), preds.size());
    }
  }
}

TEST_F(AgentTrainerFiles, BadInputNamesTheField) {
  auto message = [&](AgentTrainConfig c) {
    return test::errorMessage([&] { trainAgent(root(), dir_->path() / "bad", c, false); });
  };
  // Choices are parsed at the edge (CLI flags, config.json) and refused there, naming the value.
  EXPECT_NE(test::errorMessage([] { models::parseAgentKind("seq2seq"); }).find("seq2seq"), std::string::npos);
  io::Json stored = tiny("tdstp").toJson();
  stored["agent"] = "seq2seq";
  EXPECT_NE(test::errorMessage([&] { AgentTrainConfig::fromJson(stored, "config.json"); }).find("seq2seq"),
            std::string::npos);
  AgentTrainConfig c = tiny("win-stp");
  c.locality.clear();
  EXPECT_NE(message(c).find("--locality"), std::string::npos);
  c = tiny("tdstp");
  c.features = dir_->path() / "missing.hdf5";
  EXPECT_NE(message(c).find("missing.hdf5"), std::string::npos);
  EXPECT_NE(test::errorMessage([] { parseMapSource("oracle"); }).find("oracle"), std::string::npos);
  // A number out of its range is named with its value; one that does not fit its type too.
  c = tiny("tdstp");
  c.maxActions = 0;
  EXPECT_NE(message(c).find("maxActions"), std::string::npos);
  stored = tiny("tdstp").toJson();
  stored["batchSize"] = 4294967297LL;
  EXPECT_NE(test::errorMessage([&] { AgentTrainConfig::fromJson(stored, "config.json"); }).find("batchSize"),
            std::string::npos);
  // A corrupt checkpoint is refused with its file named.
  const fs::path run = dir_->path() / "corrupt";
  c = tiny("vlnbert");
  c.iterations = 3;
  trainAgent(root(), run, c, false);
  std::ofstream(run / "last.pt", std::ios::trunc) << "not a checkpoint";
  const std::string m = test::errorMessage([&] { trainAgent(root(), run, c, true); });
  EXPECT_NE(m.find("last.pt"), std::string::npos) << m;
}

TEST(HistoryTeacher, PrefersTheNodeFurthestAlongTheReferencePath) {
  using detail::historyTeacherTarget;
  const std::vector<int32_t> path{7, 10, 11, 12};
  const auto distance = [](int32_t node) { return node == 99 ? 0.0 : 5.0; };
  // Stop at node 10 (path index 1), a jump back to 7 (index 0), a candidate 11 (index 2) and an
  // off-path candidate 99 that is nearer the goal: the path wins.
  EXPECT_EQ(historyTeacherTarget({{5, 10}, {0, 7}, {6, 11}, {7, 99}}, path, distance), 6);
  // Standing on the goal: stop.
  EXPECT_EQ(historyTeacherTarget({{5, 12}, {0, 11}, {6, 99}}, path, distance), 5);
  // A jump back onto the path beats leaving it.
  EXPECT_EQ(historyTeacherTarget({{5, 40}, {1, 10}, {6, 99}}, path, distance), 1);
}

TEST(HistoryTeacher, OffThePathTakesTheNodeNearestTheGoalAndStopOnTies) {
  using detail::historyTeacherTarget;
  const std::vector<int32_t> path{1, 2, 3};
  const auto distance = [](int32_t node) { return node == 51 ? 1.0 : node == 52 ? 2.0 : 3.0; };
  EXPECT_EQ(historyTeacherTarget({{5, 50}, {6, 51}, {7, 52}}, path, distance), 6);
  EXPECT_EQ(historyTeacherTarget({{5, 50}, {6, 53}}, path, distance), 5);  // equal: stop
  EXPECT_THROW(historyTeacherTarget({}, path, distance), Error);
}

}  // namespace
}  // namespace winnav::train
