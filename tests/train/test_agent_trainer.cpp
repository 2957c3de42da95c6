// Agent training on a small generated world with semantic features: a seeded tiny imitation run
// beats the random agent, a run resumed from its checkpoint repeats an uninterrupted one
// exactly (A2C sampling included), a WIN agent on the ground-truth map writes a valid
// submission with multi-hop moves expanded, and bad input is refused with the field named.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <tuple>

#include "../TestUtil.h"
#include "TrainTestWorld.h"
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
#include "AgentContext.h"
#include "AgentEval.h"
#include "AgentLosses.h"
#include "Rollout.h"
#include "RunFolder.h"
#include "winnav/models/StateDict.h"
#include "winnav/train/AgentProfile.h"
#include "winnav/train/AgentTrainer.h"
#include "winnav/train/Distributed.h"
#include "winnav/train/Interop.h"
#include "winnav/train/LocalityTrainer.h"
#include "winnav/world/Augment.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::train {
namespace {

// The map source `name` over a run's own ("": none).
RunOverrides mapOverride(const char* name) {
  RunOverrides o;
  if (*name) o.map = parseMapSource(name);
  return o;
}

namespace fs = std::filesystem;

class AgentTrainerFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    world::WorldConfig c = world::WorldConfig::forHouses(4, 23);
    c.r2rPathsPerHouse = 16;
    c.reveriePerHouse = 1;
    test::makeTrainTestWorld(root(), c, features(), vocab());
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
  // A TD-STP run of `iterations` that validates once, at its end.
  static AgentTrainConfig tinyRun(int32_t iterations) {
    AgentTrainConfig c = tiny("tdstp");
    c.iterations = iterations;
    c.validateEvery = iterations;
    return c;
  }
  // The validation lines of log.jsonl (with iterationLines, every line is one or the other).
  static std::vector<io::Json> logLines(const fs::path& run) { return linesWith(run, "val_unseen"); }
  static std::vector<io::Json> iterationLines(const fs::path& run) { return linesWith(run, "train"); }
  static std::vector<io::Json> linesWith(const fs::path& run, const char* key) {
    std::ifstream in(run / "log.jsonl");
    std::vector<io::Json> out;
    for (std::string line; std::getline(in, line);) {
      io::Json j = io::Json::parse(line);
      if (j.contains(key)) out.push_back(std::move(j));
    }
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
  // A line of scalars per iteration, for learning curves.
  const std::vector<io::Json> its = iterationLines(run);
  ASSERT_EQ(its.size(), 300u);
  EXPECT_EQ(its.size() + logLines(run).size(), linesWith(run, "iteration").size());
  EXPECT_EQ(its.back().at("iteration"), 300);
  for (const char* key : {"loss", "il", "target", "episodes_per_s", "lr"}) EXPECT_TRUE(its.back().at("train").contains(key)) << key;
  EXPECT_GT(its.back().at("train").at("episodes_per_s").get<double>(), 0);
  EXPECT_LT(its.back().at("train").at("il").get<double>(), its.front().at("train").at("il").get<double>());
  EXPECT_DOUBLE_EQ(its[9].at("train").at("lr").get<double>(), 1e-3 * 10 / 30);  // warm-up
  // Teacher forcing reports how often the agent's own choice was the teacher's; it learns to
  // agree. A teacher-forced episode's SR says nothing, so there is no train_sr.
  auto meanAgreement = [&](size_t from, size_t to) {
    double sum = 0;
    for (size_t i = from; i < to; ++i) {
      const double a = its[i].at("train").at("teacher_agreement").get<double>();
      EXPECT_GE(a, 0.0);
      EXPECT_LE(a, 100.0);
      sum += a;
    }
    return sum / static_cast<double>(to - from);
  };
  const double early = meanAgreement(0, 30), late = meanAgreement(270, 300);
  std::printf("teacher's action chosen: %.1f%% in the first 30 iterations, %.1f%% in the last 30\n", early, late);
  EXPECT_GT(late, early + 10.0);
  EXPECT_FALSE(its.back().at("train").contains("train_sr"));
  EXPECT_TRUE(logLines(run).back().contains("teacher_agreement"));
  EXPECT_FALSE(logLines(run).back().contains("train_sr"));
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

// --select val_seen: best.pt follows val_seen's SPL, so val_unseen's scores play no part in
// the choice (the default follows val_unseen's, as above).
TEST_F(AgentTrainerFiles, SelectValSeenChoosesBestByValSeenSpl) {
  AgentTrainConfig c = tiny("tdstp");
  c.iterations = 8;
  c.validateEvery = 1;
  c.select = SelectSplit::kValSeen;
  const fs::path run = dir_->path() / "select-val-seen";
  const AgentTrainReport r = trainAgent(root(), run, c, false);
  double best = -1;
  int32_t bestIteration = 0, unseenBestIteration = 0;
  double unseenBest = -1;
  for (const io::Json& line : logLines(run)) {
    const double seen = line.at("val_seen").at("spl").get<double>();
    const double unseen = line.at("val_unseen").at("spl").get<double>();
    const auto it = line.at("iteration").get<int32_t>();
    EXPECT_EQ(line.at("best").get<bool>(), seen > best) << "iteration " << it;
    if (seen > best) best = seen, bestIteration = it;
    if (unseen > unseenBest) unseenBest = unseen, unseenBestIteration = it;
  }
  std::printf("best val_seen SPL at %d, best val_unseen SPL at %d\n", bestIteration, unseenBestIteration);
  EXPECT_EQ(r.bestIteration, bestIteration);
  // best.pt is that validation's model: scored again, it gives that line's val_seen SPL.
  EXPECT_DOUBLE_EQ(r.valSeen.get("spl"), best);
  EXPECT_NE(io::readJsonFile(run / "config.json").at("selection").get<std::string>().find("val_seen SPL"),
            std::string::npos);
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

// kill -9 at every step of writing a checkpoint set (the model, the optimizer, the set's
// folder, last.json, the last.pt links), then --resume: the run ends as the uninterrupted one,
// every iteration logged once with the same loss.
TEST_F(AgentTrainerFiles, KilledWhileCheckpointingResumesToTheUninterruptedRun) {
  AgentTrainConfig c = tiny("tdstp");
  c.validateEvery = 2;  // checkpoints at 2, 4 and 6; the kill comes while writing the one at 4
  const fs::path whole = dir_->path() / "kill_whole";
  trainAgent(root(), whole, c, false);
  const auto expected = iterationLines(whole);
  ASSERT_EQ(expected.size(), 6u);
  for (detail::CheckpointStep step :
       {detail::CheckpointStep::kModelWritten, detail::CheckpointStep::kOptimizerWritten,
        detail::CheckpointStep::kSetInPlace, detail::CheckpointStep::kStateWritten,
        detail::CheckpointStep::kLinksUpdated}) {
    const fs::path run = dir_->path() / ("kill_" + std::to_string(static_cast<int>(step)));
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      detail::setCheckpointHook([step](detail::CheckpointStep at, int64_t tag) {
        if (at == step && tag == 4) raise(SIGKILL);
      });
      try {
        trainAgent(root(), run, c, false);
      } catch (...) {
      }
      _exit(3);  // not killed: the test fails below
    }
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "step " << static_cast<int>(step);
    const int64_t resumedFrom = io::readJsonFile(run / "last.json").at("iteration").get<int64_t>();
    EXPECT_EQ(resumedFrom, step >= detail::CheckpointStep::kStateWritten ? 4 : 2) << static_cast<int>(step);
    trainAgent(root(), run, c, true);
    const auto got = iterationLines(run);
    ASSERT_EQ(got.size(), expected.size()) << "step " << static_cast<int>(step);
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].at("iteration"), expected[i].at("iteration"));
      EXPECT_DOUBLE_EQ(got[i].at("train").at("loss").get<double>(), expected[i].at("train").at("loss").get<double>())
          << "step " << static_cast<int>(step) << ", iteration " << i + 1;
    }
    EXPECT_DOUBLE_EQ(logLines(run).back().at("val_unseen").at("spl").get<double>(),
                     logLines(whole).back().at("val_unseen").at("spl").get<double>());
    EXPECT_EQ(logLines(run).size(), 3u);
    // One set is left, the one last.json names, and last.pt is its model.
    std::vector<fs::path> sets;
    for (const auto& e : fs::directory_iterator(run / "checkpoints")) sets.push_back(e.path().filename());
    EXPECT_EQ(sets, std::vector<fs::path>{"6"});
    EXPECT_EQ(fs::file_size(run / "last.pt"), fs::file_size(run / "checkpoints" / "6" / "model.pt"));
  }
}

// A full disk while a checkpoint is written (a file-size limit stands in for it: writes past it
// fail with EFBIG): training stops with an error naming the file, never an abort; the previous
// checkpoint stays the latest, nothing half-written is left, and --resume ends as the
// uninterrupted run.
TEST_F(AgentTrainerFiles, AFullDiskWhileCheckpointingKeepsThePreviousCheckpoint) {
  AgentTrainConfig c = tiny("tdstp");
  c.validateEvery = 2;
  const fs::path whole = dir_->path() / "full_whole", run = dir_->path() / "full";
  trainAgent(root(), whole, c, false);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    signal(SIGXFSZ, SIG_IGN);
    // Once the model of the checkpoint at 4 is written, no file may grow past 64 KiB (the
    // optimizer state is MBs): the set being written must be dropped.
    detail::setCheckpointHook([](detail::CheckpointStep at, int64_t tag) {
      if (at != detail::CheckpointStep::kModelWritten || tag != 4) return;
      rlimit limit{};
      getrlimit(RLIMIT_FSIZE, &limit);
      limit.rlim_cur = 64 * 1024;
      setrlimit(RLIMIT_FSIZE, &limit);
    });
    int code = 3;  // trained on: the test fails below
    try {
      trainAgent(root(), run, c, false);
    } catch (const Error& e) {
      std::fprintf(stderr, "%s\n", e.what());
      const std::string m = e.what();
      code = m.find("optim.pt") != std::string::npos && m.find("(disk full?)") != std::string::npos ? 0 : 4;
    } catch (...) {
      code = 5;
    }
    _exit(code);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  ASSERT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(io::readJsonFile(run / "last.json").at("iteration").get<int64_t>(), 2);
  std::vector<fs::path> left;
  for (const auto& e : fs::recursive_directory_iterator(run)) {
    if (e.path().filename().string().find(".tmp") != std::string::npos) left.push_back(e.path());
  }
  EXPECT_TRUE(left.empty()) << left.front();
  trainAgent(root(), run, c, true);
  const auto expected = iterationLines(whole), got = iterationLines(run);
  ASSERT_EQ(got.size(), expected.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_DOUBLE_EQ(got[i].at("train").at("loss").get<double>(), expected[i].at("train").at("loss").get<double>())
        << "iteration " << i + 1;
  }
  EXPECT_DOUBLE_EQ(logLines(run).back().at("val_unseen").at("spl").get<double>(),
                   logLines(whole).back().at("val_unseen").at("spl").get<double>());
}

// A damaged or absurd checkpoint is refused by name, never trained on.
TEST_F(AgentTrainerFiles, DamagedOrImpossibleCheckpointsAreRefused) {
  AgentTrainConfig c = tinyRun(2);
  const fs::path run = dir_->path() / "damaged";
  trainAgent(root(), run, c, false);
  AgentTrainConfig more = c;
  more.iterations = 4;
  const fs::path model = run / "checkpoints" / "2" / "model.pt";
  const std::string good = test::readText(model);
  {
    std::string bad = good;
    for (size_t k = 0; k < 8; ++k) bad[bad.size() / 2 + k] ^= 0x5a;  // 8 flipped bytes inside the weights
    fs::remove(model);  // last.pt is a hard link to it: write a new file, leave last.pt alone
    test::writeText(model, bad);
  }
  EXPECT_THAT(test::errorMessage([&] { trainAgent(root(), run, more, true); }),
              ::testing::AllOf(::testing::HasSubstr("model.pt: damaged"), ::testing::HasSubstr("checksum")));
  fs::remove(model);
  test::writeText(model, good);
  const io::Json last = io::readJsonFile(run / "last.json");
  for (const auto& [field, value, message] :
       std::vector<std::tuple<std::string, int64_t, std::string>>{{"iteration", 3000000000, "is not an iteration of this run"},
                                                                   {"iteration", -7, "is not an iteration of this run"},
                                                                   {"best_iteration", 5, "is not an iteration up to"}}) {
    io::Json bad = last;
    bad[field] = value;
    test::writeText(run / "last.json", bad.dump());
    const std::string msg = test::errorMessage([&] { trainAgent(root(), run, more, true); });
    EXPECT_THAT(msg, ::testing::AllOf(::testing::HasSubstr("last.json: field '" + field + "'"), ::testing::HasSubstr(message)))
        << msg;
  }
  test::writeText(run / "last.json", last.dump());
  EXPECT_EQ(trainAgent(root(), run, more, true).lastIteration, 4);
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
          runTrainedAgent(root(), run, "val_unseen", mapOverride(map));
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

// --locality: a WIN run navigates on another predictor of its grid (its best.pt is the one read:
// a damaged copy is named), and a predictor of another grid, or an agent without a map, is
// refused naming the files.
TEST_F(AgentTrainerFiles, AnotherPredictorReplacesTheRunsOwn) {
  LocalityTrainConfig lc;
  lc.epochs = 1;
  lc.mapChannels = 8;
  lc.decoderDim = 32;
  lc.hiddenDim = 32;
  lc.seed = 9;
  const fs::path other = dir_->path() / "loc_other", coarse = dir_->path() / "loc_g3";
  trainLocalityPredictor(root(), features(), other, lc, false);
  lc.grid = 3;
  trainLocalityPredictor(root(), features(), coarse, lc, false);
  AgentTrainConfig c = tiny("win-stp");
  c.iterations = 3;
  const fs::path run = dir_->path() / "win-other-predictor";
  trainAgent(root(), run, c, false);
  RunOverrides o;
  o.locality = other;
  const auto preds = runTrainedAgent(root(), run, "val_unseen", o);
  const eval::TaskData data = eval::TaskData::load(root(), io::Task::kR2R, "val_unseen");
  ASSERT_EQ(preds.size(), data.episodes.size());
  EXPECT_NO_THROW(eval::validateSubmission(preds, data.episodes, data.graphs, "preds"));
  // The override's best.pt is what loads.
  const fs::path damaged = dir_->path() / "loc_damaged";
  fs::copy(other, damaged, fs::copy_options::recursive);
  std::ofstream(damaged / "best.pt", std::ios::trunc) << "not a model";
  o.locality = damaged;
  EXPECT_THAT(test::errorMessage([&] { runTrainedAgent(root(), run, "val_unseen", o); }),
              test::HasSubstr((damaged / "best.pt").string()));
  o.locality = coarse;
  const std::string grid = test::errorMessage([&] { runTrainedAgent(root(), run, "val_unseen", o); });
  EXPECT_THAT(grid, test::HasSubstr("loc_g3/config.json: grid 3"));
  EXPECT_THAT(grid, test::HasSubstr((locality() / "config.json").string()));
  const fs::path plain = dir_->path() / "tdstp-no-map";
  AgentTrainConfig t = tiny("tdstp");
  t.iterations = 1;
  t.validateEvery = 1;
  trainAgent(root(), plain, t, false);
  o.locality = other;
  EXPECT_THAT(test::errorMessage([&] { runTrainedAgent(root(), plain, "val_unseen", o); }),
              test::HasSubstr("reads no locality map"));
}

// --room-prior-eps: the fusion's ε is a config.json field, and agent run can replace it (the ε
// sweep on val_seen) for a WIN agent only.
TEST_F(AgentTrainerFiles, TheFusionEpsilonComesFromTheRunOrTheOverride) {
  AgentTrainConfig c = tiny("win-vlnbert");
  c.map = MapSource::kGroundTruth;
  c.iterations = 3;
  c.validateEvery = 3;
  const fs::path run = dir_->path() / "win-eps";
  trainAgent(root(), run, c, false);
  EXPECT_DOUBLE_EQ(io::readJsonFile(run / "config.json").at("train").at("roomPriorEps").get<double>(), 0.1);
  auto trajectories = [&](std::optional<double> eps) {
    RunOverrides o;
    o.roomPriorEps = eps;
    std::vector<std::vector<std::string>> out;
    for (const eval::Prediction& p : runTrainedAgent(root(), run, "val_unseen", o)) {
      out.emplace_back();
      for (const auto& step : p.trajectory) out.back().push_back(step.viewpoint);
    }
    return out;
  };
  const auto own = trajectories(std::nullopt);
  EXPECT_EQ(trajectories(0.1), own);  // the run's own value
  EXPECT_NE(trajectories(100.0), own);  // a map that barely weighs moves the agent
  RunOverrides bad;
  bad.roomPriorEps = 0.0;
  EXPECT_THAT(test::errorMessage([&] { runTrainedAgent(root(), run, "val_unseen", bad); }),
              test::HasSubstr("--room-prior-eps"));
  const fs::path plain = dir_->path() / "tdstp-no-fusion";
  AgentTrainConfig t = tiny("tdstp");
  t.iterations = 1;
  t.validateEvery = 1;
  trainAgent(root(), plain, t, false);
  bad.roomPriorEps = 0.5;
  const std::string m = test::errorMessage([&] { runTrainedAgent(root(), plain, "val_unseen", bad); });
  EXPECT_THAT(m, test::HasSubstr((plain / "config.json").string()));
  EXPECT_THAT(m, test::HasSubstr("no map fusion"));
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
  // A [36, D] file without depth summaries: fine for TD-STP and for the GT map, refused for
  // the predicted map (the predictor's mapper projects by depth) with the reason.
  {
    const fs::path flat = dir_->path() / "flat.hdf5";
    test::writeWithoutDepth(features(), flat);
    c = tiny("win-vlnbert");
    c.features = flat;
    c.iterations = 1;
    EXPECT_THAT(message(c), ::testing::AllOf(::testing::HasSubstr("flat.hdf5"), ::testing::HasSubstr("no depth summaries"),
                                             ::testing::HasSubstr("egocentric mapper")));
    c.map = MapSource::kGroundTruth;
    EXPECT_NO_THROW(trainAgent(root(), dir_->path() / "flat_gt", c, false));
    c = tiny("tdstp");
    c.features = flat;
    c.iterations = 1;
    EXPECT_NO_THROW(trainAgent(root(), dir_->path() / "flat_tdstp", c, false));
  }
  // A number out of its range is named with its value; one that does not fit its type too.
  c = tiny("tdstp");
  c.maxActions = 0;
  EXPECT_NE(message(c).find("maxActions"), std::string::npos);
  stored = tiny("tdstp").toJson();
  stored["batchSize"] = 4294967297LL;
  EXPECT_NE(test::errorMessage([&] { AgentTrainConfig::fromJson(stored, "config.json"); }).find("batchSize"),
            std::string::npos);
  // A corrupt checkpoint is refused with its file named (last.pt links to the set's model).
  const fs::path run = dir_->path() / "corrupt";
  c = tiny("vlnbert");
  c.iterations = 3;
  trainAgent(root(), run, c, false);
  std::ofstream(run / "last.pt", std::ios::trunc) << "not a checkpoint";
  const std::string m = test::errorMessage([&] { trainAgent(root(), run, c, true); });
  EXPECT_NE(m.find("checkpoints/3/model.pt: damaged"), std::string::npos) << m;
}

// The parameters of a saved module by dotted name.
void readWeights(torch::serialize::InputArchive& a, const std::string& prefix,
                 std::map<std::string, torch::Tensor>& out) {
  for (const std::string& k : a.keys()) {
    torch::Tensor t;
    if (a.try_read(k, t)) {
      out[prefix + k] = t;
      continue;
    }
    torch::serialize::InputArchive child;
    if (a.try_read(k, child)) readWeights(child, prefix + k + ".", out);
  }
}
std::map<std::string, torch::Tensor> weights(const fs::path& file) {
  torch::serialize::InputArchive a;
  a.load_from(file.string());
  std::map<std::string, torch::Tensor> out;
  readWeights(a, "", out);
  return out;
}
// The largest absolute difference between two saved modules of the same shape.
double maxDifference(const fs::path& a, const fs::path& b) {
  const auto wa = weights(a), wb = weights(b);
  EXPECT_EQ(wa.size(), wb.size());
  EXPECT_GT(wa.size(), 10u);
  double worst = 0;
  for (const auto& [name, t] : wa) {
    const auto it = wb.find(name);
    if (it == wb.end()) {
      ADD_FAILURE() << name << " missing from " << b;
      continue;
    }
    worst = std::max(worst, (t - it->second).abs().max().item<double>());
  }
  return worst;
}

// Runs `rankRun` as rank 1 of 2 in a forked child and as rank 0 here, over loopback c10d/Gloo.
void runTwoRanks(const std::function<void(const RankSpec&)>& rankRun) {
  RankSpec spec;
  spec.worldSize = 2;
  spec.masterPort = freeLoopbackPort();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    int rc = 0;
    try {
      RankSpec one = spec;
      one.rank = 1;
      rankRun(one);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rank 1: %s\n", e.what());
      rc = 1;
    }
    _exit(rc);
  }
  try {
    rankRun(spec);
  } catch (const std::exception& e) {
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
    FAIL() << "rank 0: " << e.what();
  }
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "rank 1 failed";
}

TEST_F(AgentTrainerFiles, TwoRanksTrainAsOneProcessOnTheUnionOfTheirBatches) {
  AgentTrainConfig c = tinyRun(4);
  c.dropout = 0;  // dropout is drawn per rank; without it the two runs are the same maths
  c.featureDropout = 0;
  c.batchSize = 4;
  const fs::path ranks = dir_->path() / "ranks", one = dir_->path() / "one";
  runTwoRanks([&](const RankSpec& spec) {
    TrainSession s;
    s.ranks = spec;
    const AgentTrainReport r = trainAgent(root(), ranks, c, s);
    EXPECT_EQ(r.lastIteration, 4);
  });
  AgentTrainConfig union8 = c;
  union8.batchSize = 8;
  trainAgent(root(), one, union8, false);
  // The same maths: the loss of every iteration (the mean of both ranks') and the validation
  // scores agree. Weights are compared through what they compute: a few biases (the action and
  // target heads' last ones, the layer norms feeding them) shift every logit of a softmax alike,
  // so their gradient is zero but for rounding, which AdamW's first steps turn into ±lr moves of
  // either sign without changing any output.
  const auto rankLoss = iterationLines(ranks), oneLoss = iterationLines(one);
  ASSERT_EQ(rankLoss.size(), 4u);
  ASSERT_EQ(oneLoss.size(), 4u);
  double worstLoss = 0;
  for (size_t i = 0; i < 4; ++i) {
    const double a = rankLoss[i].at("train").at("loss").get<double>(), b = oneLoss[i].at("train").at("loss").get<double>();
    worstLoss = std::max(worstLoss, std::abs(a - b) / std::abs(b));
  }
  std::printf("2 ranks x 4 vs 1 process x 8, 4 iterations: largest relative loss difference %.3g\n", worstLoss);
  EXPECT_LT(worstLoss, 1e-5);
  EXPECT_DOUBLE_EQ(logLines(ranks)[0].at("val_unseen").at("spl").get<double>(),
                   logLines(one)[0].at("val_unseen").at("spl").get<double>());
  // A different run is told apart by the same check.
  AgentTrainConfig other = union8;
  other.seed = c.seed + 1;
  trainAgent(root(), dir_->path() / "other", other, false);
  const double a = iterationLines(dir_->path() / "other")[3].at("train").at("loss").get<double>();
  EXPECT_GT(std::abs(a - oneLoss[3].at("train").at("loss").get<double>()), 1e-3);
}

TEST_F(AgentTrainerFiles, ResumedTwoRankRunRepeatsAnUninterruptedOne) {
  AgentTrainConfig c = tiny("tdstp");
  c.iterations = 4;
  c.validateEvery = 2;
  c.batchSize = 3;
  c.rlWeight = 1.0;  // sampling and dropout per rank
  const fs::path whole = dir_->path() / "whole2", parts = dir_->path() / "parts2";
  runTwoRanks([&](const RankSpec& spec) {
    TrainSession s;
    s.ranks = spec;
    trainAgent(root(), whole, c, s);
  });
  AgentTrainConfig first = c;
  first.iterations = 2;
  runTwoRanks([&](const RankSpec& spec) {
    TrainSession s;
    s.ranks = spec;
    trainAgent(root(), parts, first, s);
  });
  runTwoRanks([&](const RankSpec& spec) {
    TrainSession s;
    s.ranks = spec;
    s.resume = true;
    const AgentTrainReport r = trainAgent(root(), parts, c, s);
    EXPECT_TRUE(r.finished);
  });
  EXPECT_EQ(maxDifference(whole / "last.pt", parts / "last.pt"), 0.0);
  const auto a = logLines(whole), b = logLines(parts);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_DOUBLE_EQ(a[1].at("val_unseen").at("spl").get<double>(), b[1].at("val_unseen").at("spl").get<double>());
}

TEST_F(AgentTrainerFiles, MaxMinutesStopsAtACheckpointThatResumesExactly) {
  AgentTrainConfig c = tinyRun(5);
  c.rlWeight = 1.0;
  const fs::path whole = dir_->path() / "timed_whole", parts = dir_->path() / "timed_parts";
  trainAgent(root(), whole, c, false);
  TrainSession hurry;
  hurry.maxMinutes = 1e-9;  // time is up after the first iteration
  const AgentTrainReport stopped = trainAgent(root(), parts, c, hurry);
  EXPECT_FALSE(stopped.finished);
  EXPECT_EQ(stopped.lastIteration, 1);
  EXPECT_EQ(io::readJsonFile(parts / "last.json").at("iteration").get<int64_t>(), 1);
  EXPECT_FALSE(fs::exists(parts / "report.json"));
  TrainSession resume;
  resume.resume = true;
  const AgentTrainReport done = trainAgent(root(), parts, c, resume);
  EXPECT_TRUE(done.finished);
  EXPECT_EQ(done.lastIteration, 5);
  EXPECT_TRUE(fs::exists(parts / "report.json"));
  EXPECT_EQ(maxDifference(whole / "last.pt", parts / "last.pt"), 0.0);
  hurry.maxMinutes = -1;
  EXPECT_NE(test::errorMessage([&] { trainAgent(root(), dir_->path() / "neg", c, hurry); }).find("max-minutes"),
            std::string::npos);
}

TEST_F(AgentTrainerFiles, AugmentedInstructionsFillTheirShareOfEveryBatch) {
  const fs::path augFile = dir_->path() / "aug.json";
  world::AugmentConfig ac;
  ac.paths = 30;
  const world::AugmentReport written = world::writeAugmented(root(), ac, augFile);
  AgentTrainConfig c = tiny("tdstp");
  c.aug = augFile;
  c.augRatio = 0.125;  // 1 of 8
  const detail::AgentContext ctx = detail::loadAgentContext(root(), c, {});
  const detail::AgentSplit train = detail::loadTrainSplit(ctx);
  ASSERT_EQ(train.numAugmented(), static_cast<size_t>(written.instructions));
  ASSERT_EQ(train.ids.size(), train.task.episodes.size());
  RankSpec one;
  std::map<size_t, int> augmentedSeen;
  ASSERT_GT(written.instructions, 10);
  for (int32_t it = 1; it <= written.instructions; ++it) {
    const std::vector<size_t> batch = detail::iterationBatch(it, c, train, one);
    ASSERT_EQ(batch.size(), 8u);
    int augmented = 0;
    for (const size_t i : batch) {
      ASSERT_LT(i, train.task.episodes.size());
      if (i >= train.firstAugmented) ++augmented, ++augmentedSeen[i];
    }
    EXPECT_EQ(augmented, 1) << "iteration " << it;
    // Two ranks of 4 split the same 8 instructions.
    AgentTrainConfig half = c;
    half.batchSize = 4;
    RankSpec r0, r1;
    r0.worldSize = r1.worldSize = 2;
    r1.rank = 1;
    std::vector<size_t> joined = detail::iterationBatch(it, half, train, r0);
    const std::vector<size_t> second = detail::iterationBatch(it, half, train, r1);
    joined.insert(joined.end(), second.begin(), second.end());
    EXPECT_EQ(joined, batch) << "iteration " << it;
  }
  // One epoch of the augmented instructions: each exactly once.
  EXPECT_EQ(augmentedSeen.size(), static_cast<size_t>(written.instructions));
  for (const auto& [i, n] : augmentedSeen) EXPECT_EQ(n, 1) << i;
  // A short run trains on the mix.
  c.iterations = 2;
  c.validateEvery = 2;
  EXPECT_TRUE(trainAgent(root(), dir_->path() / "aug_run", c, false).finished);
  // An augmented path in an evaluation house is refused with the file, entry and scan named.
  const std::vector<io::EpisodeRecord> unseen =
      io::loadR2R(io::DatasetPaths::open(root()).episodes(io::Task::kR2R, "val_unseen"));
  io::Json bad = io::readJsonFile(augFile);
  bad[1]["scan"] = unseen.front().scan;
  std::ofstream(dir_->path() / "aug_bad.json") << bad.dump();
  c.aug = dir_->path() / "aug_bad.json";
  const std::string m = test::errorMessage([&] { trainAgent(root(), dir_->path() / "aug_bad", c, false); });
  EXPECT_THAT(m, ::testing::HasSubstr("aug_bad.json: entry 1: field 'scan': '" + unseen.front().scan + "'"));
  EXPECT_THAT(m, ::testing::HasSubstr("train houses"));
  c.aug = dir_->path() / "aug_missing.json";
  EXPECT_THAT(test::errorMessage([&] { trainAgent(root(), dir_->path() / "aug_bad", c, false); }),
              ::testing::HasSubstr("winnav augment"));
}

// The model's shortcuts (reused text projections, [CLS]-only last text layer, only the items
// still navigating computed) against the plain computation, on the same untrained weights: the
// same greedy trajectories over a split whose episodes end at different steps, and the same
// teacher-forcing losses.
TEST_F(AgentTrainerFiles, ShortcutsChangeNoTrajectoryAndNoLoss) {
  for (const char* agent : {"vlnbert", "tdstp", "win-stp"}) {
    const detail::AgentContext c = detail::loadAgentContext(root(), tiny(agent), {});
    const detail::AgentSplit split = detail::loadAgentSplit(c, "val_unseen", 32);
    torch::manual_seed(3);
    models::NavAgent net(detail::agentOptions(c));
    net->eval();
    std::vector<eval::Prediction> preds[2];
    double il[2] = {0, 0}, target[2] = {0, 0};
    std::vector<size_t> episodes;
    for (size_t e = 0; e < 8; ++e) episodes.push_back(e);
    for (int plain = 0; plain < 2; ++plain) {
      net->setShortcuts(plain == 0);
      preds[plain] = detail::runGreedy(c, net, split);
      const detail::RolloutResult r =
          detail::Rollout(c, net, split, episodes, detail::RolloutMode::kTeacher, 1).run();
      il[plain] = r.ilLoss;
      target[plain] = r.targetLoss;
    }
    ASSERT_EQ(preds[0].size(), preds[1].size());
    std::set<size_t> lengths;
    for (size_t i = 0; i < preds[0].size(); ++i) {
      lengths.insert(preds[0][i].trajectory.size());
      ASSERT_EQ(preds[0][i].trajectory.size(), preds[1][i].trajectory.size()) << agent << " " << preds[0][i].instrId;
      for (size_t k = 0; k < preds[0][i].trajectory.size(); ++k) {
        EXPECT_EQ(preds[0][i].trajectory[k].viewpoint, preds[1][i].trajectory[k].viewpoint) << agent << " " << i;
      }
    }
    EXPECT_GT(lengths.size(), 1u) << agent << ": every episode ended at the same step; nothing was left out";
    EXPECT_NEAR(il[0], il[1], 1e-4 * std::abs(il[1])) << agent;
    EXPECT_NEAR(target[0], target[1], 1e-4 * std::abs(target[1]) + 1e-6) << agent;
  }
}

// --map-dropout: in a training pass a dropped episode's map is blank, so what the map source
// says no longer reaches the loss; greedy acting (validation, agent run) never drops a map.
TEST_F(AgentTrainerFiles, MapDropoutBlanksTrainingMapsOnly) {
  // Two contexts, each used with and without dropout (a rollout reads config.mapDropout when
  // it is built).
  auto context = [&](MapSource map) {
    AgentTrainConfig c = tiny("win-stp");
    c.map = map;
    return detail::loadAgentContext(root(), c, {});
  };
  detail::AgentContext gt = context(MapSource::kGroundTruth), random = context(MapSource::kRandom);
  const detail::AgentSplit split = detail::loadAgentSplit(gt, "val_unseen", 16);
  torch::manual_seed(4);
  models::NavAgent net(detail::agentOptions(gt));
  net->eval();  // no dropout draws: the map is the only difference
  std::vector<size_t> episodes;
  for (size_t e = 0; e < 8; ++e) episodes.push_back(e);
  auto il = [&](detail::AgentContext& c, double dropout) {
    c.config.mapDropout = dropout;
    return detail::Rollout(c, net, split, episodes, detail::RolloutMode::kTeacher, 7).run().ilLoss;
  };
  auto viewpoints = [&](detail::AgentContext& c, double dropout) {
    c.config.mapDropout = dropout;
    std::vector<std::vector<std::string>> out;
    for (const eval::Prediction& p : detail::runGreedy(c, net, split)) {
      out.emplace_back();
      for (const auto& step : p.trajectory) out.back().push_back(step.viewpoint);
    }
    return out;
  };
  const double ilGt = il(gt, 0), ilRandom = il(random, 0);
  EXPECT_GT(std::abs(ilGt - ilRandom), 1e-4 * std::abs(ilGt)) << "the map should reach the loss";
  const double ilGtDropped = il(gt, 0.999);
  EXPECT_NEAR(ilGtDropped, il(random, 0.999), 1e-6 * std::abs(ilGtDropped));
  EXPECT_GT(std::abs(ilGtDropped - ilGt), 1e-4 * std::abs(ilGt));
  // Greedy acting keeps every map.
  EXPECT_EQ(viewpoints(gt, 0.999), viewpoints(gt, 0));
  // A run records it; an agent without a map and a certain drop are refused.
  AgentTrainConfig c = tiny("win-vlnbert");
  c.map = MapSource::kGroundTruth;
  c.mapDropout = 0.5;
  c.iterations = 2;
  c.validateEvery = 2;
  const fs::path run = dir_->path() / "map-dropout";
  trainAgent(root(), run, c, false);
  EXPECT_DOUBLE_EQ(io::readJsonFile(run / "config.json").at("train").at("mapDropout").get<double>(), 0.5);
  c = tiny("tdstp");
  c.mapDropout = 0.3;
  const std::string plain = test::errorMessage([&] { trainAgent(root(), dir_->path() / "bad", c, false); });
  EXPECT_THAT(plain, ::testing::AllOf(::testing::HasSubstr("--map-dropout"), ::testing::HasSubstr("reads no locality map")));
  c = tiny("win-stp");
  c.mapDropout = 1;
  EXPECT_THAT(test::errorMessage([&] { trainAgent(root(), dir_->path() / "bad", c, false); }),
              ::testing::HasSubstr("mapDropout"));
}

TEST(LearningRate, WarmUpThenTheSchedule) {
  AgentTrainConfig c;
  c.lr = 1e-3;
  c.iterations = 110;
  c.warmup = 10;
  EXPECT_DOUBLE_EQ(c.learningRate(5), 5e-4);
  EXPECT_DOUBLE_EQ(c.learningRate(60), 1e-3);
  EXPECT_DOUBLE_EQ(c.learningRate(110), 1e-3);
  c.lrFinal = 0.1;
  c.lrSchedule = LrSchedule::kLinear;
  EXPECT_DOUBLE_EQ(c.learningRate(10), 1e-3);
  EXPECT_NEAR(c.learningRate(60), 1e-3 * (1 - 0.9 * 0.5), 1e-15);
  EXPECT_NEAR(c.learningRate(110), 1e-4, 1e-15);
  c.lrSchedule = LrSchedule::kCosine;
  EXPECT_DOUBLE_EQ(c.learningRate(10), 1e-3);
  EXPECT_NEAR(c.learningRate(60), 1e-3 * (0.1 + 0.9 * 0.5), 1e-15);
  EXPECT_NEAR(c.learningRate(110), 1e-4, 1e-15);
  EXPECT_NEAR(c.learningRate(500), 1e-4, 1e-15);  // an extended run stays at the end
  for (int32_t it = 11; it <= 110; ++it) EXPECT_LE(c.learningRate(it), c.learningRate(it - 1)) << it;
}

TEST_F(AgentTrainerFiles, InitStartsFromAnotherRunsModel) {
  AgentTrainConfig c = tinyRun(3);
  const fs::path base = dir_->path() / "init_base", tuned = dir_->path() / "init_tuned";
  trainAgent(root(), base, c, false);
  AgentTrainConfig f = c;
  f.init = base / "best.pt";
  f.lr = 1e-12;  // one step that moves nothing: best.pt is the model it started from
  f.weightDecay = 0;
  f.iterations = 1;
  f.validateEvery = 1;
  trainAgent(root(), tuned, f, false);
  EXPECT_LT(maxDifference(base / "best.pt", tuned / "best.pt"), 1e-8);
  // Without --init the same seed starts from fresh weights, three steps away from best.pt.
  f.init.clear();
  trainAgent(root(), dir_->path() / "init_none", f, false);
  EXPECT_GT(maxDifference(base / "best.pt", dir_->path() / "init_none" / "best.pt"), 1e-5);
  // A model of another shape is refused with its file named.
  f.init = base / "best.pt";
  f.agent = models::AgentKind::kVlnBert;
  const std::string m = test::errorMessage([&] { trainAgent(root(), dir_->path() / "init_bad", f, false); });
  EXPECT_THAT(m, ::testing::HasSubstr("best.pt"));
  EXPECT_THAT(m, ::testing::HasSubstr("--init"));
}

TEST_F(AgentTrainerFiles, TheMediumProfileIsSmallAtTwiceTheWidth) {
  // Each profile's shape, as the trainer and `bench agent` build it.
  const auto small = profileOptions(Profile::kSmall, models::AgentKind::kTdStp, 74);
  const auto medium = profileOptions(parseEnum<Profile>("medium", "train", "profile"), models::AgentKind::kTdStp, 74);
  const auto paper = profileOptions(Profile::kPaper, models::AgentKind::kTdStp, 74);
  EXPECT_EQ(small.hidden(), 128);
  EXPECT_EQ(medium.hidden(), 256);
  EXPECT_EQ(paper.hidden(), 768);
  EXPECT_EQ(medium.text.intermediate, 2 * small.text.intermediate);
  EXPECT_EQ(medium.text.layers, small.text.layers);
  EXPECT_EQ(medium.crossLayers, small.crossLayers);
  EXPECT_THAT(test::errorMessage([] { parseEnum<Profile>("large", "train", "profile"); }), ::testing::HasSubstr("large"));
  // A medium run trains, records its profile, and its model is 256 wide.
  AgentTrainConfig c = tinyRun(2);
  c.profile = Profile::kMedium;
  const fs::path run = dir_->path() / "medium";
  trainAgent(root(), run, c, false);
  EXPECT_EQ(io::readJsonFile(run / "config.json").at("train").at("profile").get<std::string>(), "medium");
  size_t wide = 0;
  for (const auto& [name, t] : weights(run / "best.pt")) {
    if (t.dim() == 1 && t.size(0) == 256) ++wide;
    // target_head's inner layer is h / 2 wide in every profile.
    if (name.find("target_head") == std::string::npos) EXPECT_FALSE(t.dim() == 1 && t.size(0) == 128) << name;
  }
  EXPECT_GT(wide, 10u);
  // A small model is no start for a medium one: refused, naming the file.
  AgentTrainConfig s = tinyRun(1);
  trainAgent(root(), dir_->path() / "medium_small_base", s, false);
  c.init = dir_->path() / "medium_small_base" / "best.pt";
  const std::string m = test::errorMessage([&] { trainAgent(root(), dir_->path() / "medium_bad", c, false); });
  EXPECT_THAT(m, ::testing::HasSubstr("medium_small_base/best.pt"));
}

TEST_F(AgentTrainerFiles, RunFoldersWrittenBeforeNewerFieldsStillResume) {
  AgentTrainConfig c = tinyRun(3);
  const fs::path run = dir_->path() / "older";
  trainAgent(root(), run, c, false);
  io::Json cfg = io::readJsonFile(run / "config.json");
  for (const char* added : {"lrSchedule", "lrFinal", "aug", "augRatio", "init"}) {
    ASSERT_TRUE(cfg["train"].contains(added)) << added;
    cfg["train"].erase(added);
  }
  std::ofstream(run / "config.json") << cfg.dump(1);
  c.iterations = 4;
  const AgentTrainReport r = trainAgent(root(), run, c, true);
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.config.lrSchedule, LrSchedule::kConstant);
  EXPECT_TRUE(r.config.aug.empty());
  // A line per training call: which iterations, how long, on how many processes.
  std::ifstream in(run / "sessions.jsonl");
  std::vector<io::Json> sessions;
  for (std::string line; std::getline(in, line);) sessions.push_back(io::Json::parse(line));
  ASSERT_EQ(sessions.size(), 2u);
  EXPECT_EQ(sessions[0].at("first_iteration"), 1);
  EXPECT_EQ(sessions[0].at("last_iteration"), 3);
  EXPECT_EQ(sessions[1].at("first_iteration"), 4);
  EXPECT_EQ(sessions[1].at("last_iteration"), 4);
  EXPECT_EQ(sessions[1].at("processes"), 1);
  EXPECT_GT(sessions[1].at("seconds").get<double>(), 0);
}

TEST_F(AgentTrainerFiles, InstructionAblationsReplaceWhatTheAgentReads) {
  AgentTrainConfig c = tinyRun(3);
  const fs::path run = dir_->path() / "ablation";
  trainAgent(root(), run, c, false);
  const detail::AgentContext ctx = detail::loadAgentContext(root(), c, {});
  auto split = [&](InstructionSource source) {
    detail::AgentSplit d = detail::loadAgentSplit(ctx, "val_unseen", 0);
    detail::replaceInstructions(ctx, d, source);
    return d;
  };
  const detail::AgentSplit given = split(InstructionSource::kAsGiven), none = split(InstructionSource::kNone),
                           mismatched = split(InstructionSource::kMismatched);
  const sim::EpisodeSet& eps = given.task.episodes;
  ASSERT_GT(eps.size(), 6u);
  std::set<int32_t> records;
  for (size_t i = 0; i < eps.size(); ++i) {
    records.insert(eps[i].record);
    EXPECT_EQ(none.ids[i], (std::vector<int64_t>{ctx.tokenizer->clsId(), ctx.tokenizer->sepId()}));
    EXPECT_EQ(none.roomType[i], knowledge::instructedRoomType(""));
    // Another path's instruction, from the same scan where it has another path.
    size_t from = eps.size();
    for (size_t j = 0; j < eps.size(); ++j) {
      if (given.ids[j] == mismatched.ids[i] && eps[j].record != eps[i].record) from = j;
    }
    ASSERT_LT(from, eps.size()) << eps[i].instrId << " kept its own instruction";
    EXPECT_EQ(mismatched.roomType[i], given.roomType[from]);
  }
  ASSERT_GT(records.size(), 1u);
  // Run through the public entry point: the same instruction ids in the same order, and
  // without instructions the episodes of one path (same start and heading) walk alike.
  const auto asGiven = runTrainedAgent(root(), run, "val_unseen");
  RunOverrides noInstructions;
  noInstructions.instructions = InstructionSource::kNone;
  const auto blind = runTrainedAgent(root(), run, "val_unseen", noInstructions);
  ASSERT_EQ(blind.size(), asGiven.size());
  std::map<int32_t, std::vector<std::string>> walks;
  for (size_t i = 0; i < blind.size(); ++i) {
    EXPECT_EQ(blind[i].instrId, asGiven[i].instrId);
    std::string walk;
    for (const auto& p : blind[i].trajectory) walk += p.viewpoint + " ";
    walks[eps[i].record].push_back(walk);
  }
  for (const auto& [record, w] : walks) {
    for (const std::string& other : w) EXPECT_EQ(other, w.front()) << "path " << record;
  }
  EXPECT_THAT(test::errorMessage([] { parseInstructionSource("blank"); }), ::testing::HasSubstr("blank"));
}

TEST(RankEnvironment, TorchrunVariablesAreReadAndChecked) {
  ::unsetenv("WORLD_SIZE");
  EXPECT_FALSE(rankFromEnvironment().distributed());
  ::setenv("WORLD_SIZE", "3", 1);
  ::setenv("RANK", "2", 1);
  ::setenv("MASTER_ADDR", "10.0.0.7", 1);
  ::setenv("MASTER_PORT", "29511", 1);
  const RankSpec s = rankFromEnvironment();
  EXPECT_EQ(s.rank, 2);
  EXPECT_EQ(s.worldSize, 3);
  EXPECT_EQ(s.masterAddr, "10.0.0.7");
  EXPECT_EQ(s.masterPort, 29511);
  ::setenv("RANK", "3", 1);
  EXPECT_NE(test::errorMessage([] { rankFromEnvironment(); }).find("RANK must be in 0..2, got 3"), std::string::npos);
  ::setenv("RANK", "x", 1);
  EXPECT_NE(test::errorMessage([] { rankFromEnvironment(); }).find("'x' is not an integer"), std::string::npos);
  ::setenv("RANK", "0", 1);
  ::setenv("MASTER_PORT", "70000", 1);
  EXPECT_NE(test::errorMessage([] { rankFromEnvironment(); }).find("MASTER_PORT"), std::string::npos);
  for (const char* v : {"WORLD_SIZE", "RANK", "MASTER_ADDR", "MASTER_PORT"}) ::unsetenv(v);
  const int32_t port = freeLoopbackPort();
  EXPECT_GT(port, 0);
  EXPECT_LE(port, 65535);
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

// `winnav average`: runs of one start averaged element-wise into a new run folder (a model
// soup of seeds), refusing what cannot be averaged by name.
TEST(AverageAgents, BestPtIsTheElementwiseMeanOfTheRuns) {
  test::TempDir dir;
  auto run = [&](const std::string& name, const std::string& agent, uint64_t seed) {
    const fs::path d = dir.path() / name;
    fs::create_directories(d);
    torch::manual_seed(seed);
    torch::nn::Sequential net(torch::nn::Linear(3, 2), torch::nn::LayerNorm(torch::nn::LayerNormOptions({2})));
    for (auto& p : net->parameters()) p.data().uniform_(-1, 1);  // LayerNorm's start is equal in all runs
    torch::save(net, (d / "best.pt").string());
    std::ofstream(d / "config.json") << io::Json{{"train", {{"agent", agent}, {"seed", seed}}}}.dump();
    return d;
  };
  const fs::path a = run("a", "tdstp", 1), b = run("b", "tdstp", 2), c = run("c", "tdstp", 3);
  const AverageReport r = averageAgents({a, b, c}, dir.path() / "soup");
  EXPECT_EQ(r.tensors, 4);
  const models::NamedTensors soup = models::readModuleArchive(dir.path() / "soup" / "best.pt");
  std::map<std::string, torch::Tensor> sum;
  for (const fs::path& d : {a, b, c}) {
    for (const auto& [name, t] : models::readModuleArchive(d / "best.pt")) {
      sum[name] = sum.count(name) ? sum[name] + t : t;
    }
  }
  std::map<std::string, torch::Tensor> first;
  for (const auto& [name, t] : models::readModuleArchive(a / "best.pt")) first[name] = t;
  ASSERT_EQ(soup.size(), 4u);
  for (const auto& [name, t] : soup) {
    EXPECT_TRUE(torch::allclose(t, sum[name] / 3, 1e-6, 1e-7)) << name;
    EXPECT_FALSE(torch::equal(t, first[name])) << name;
  }
  // config.json is the first run's, and average.json names the runs.
  EXPECT_EQ(io::readJsonFile(dir.path() / "soup" / "config.json").at("train").at("seed"), 1);
  EXPECT_EQ(io::readJsonFile(dir.path() / "soup" / "average.json").at("averaged_from").size(), 3u);

  EXPECT_THAT(test::errorMessage([&] { averageAgents({a}, dir.path() / "one"); }), test::HasSubstr("two or more"));
  EXPECT_THAT(test::errorMessage([&] { averageAgents({a, b}, dir.path() / "soup"); }), test::HasSubstr("not empty"));
  const fs::path v = run("v", "vlnbert", 4);
  EXPECT_THAT(test::errorMessage([&] { averageAgents({a, v}, dir.path() / "x"); }),
              test::HasSubstr("field 'train.agent' is 'vlnbert'"));
  // Another architecture: a tensor of another shape is named with its file.
  const fs::path w = dir.path() / "w";
  fs::create_directories(w);
  torch::nn::Sequential wide(torch::nn::Linear(3, 4), torch::nn::LayerNorm(torch::nn::LayerNormOptions({4})));
  torch::save(wide, (w / "best.pt").string());
  fs::copy_file(a / "config.json", w / "config.json");
  EXPECT_THAT(test::errorMessage([&] { averageAgents({a, w}, dir.path() / "y"); }),
              test::HasSubstr((w / "best.pt").string() + ": '0.weight' has shape"));
  EXPECT_FALSE(fs::exists(dir.path() / "one") || fs::exists(dir.path() / "x") || fs::exists(dir.path() / "y"));
}

}  // namespace
}  // namespace winnav::train
