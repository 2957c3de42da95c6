// REVERIE agents on a small generated world with semantic features: the object tokens list what
// the viewpoint sees (largest boxes first, their categories and names), a seeded tiny run
// grounds better than the random agent, a stop where nothing is visible gives predObjId -1 and
// a clean score, the submission keeps the leaderboard's schema, an R2R model can start a
// REVERIE one, and the stop gate of agent run --stop-needs-mention searches on.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>

#include "../TestUtil.h"
#include "TrainTestWorld.h"
#include "AgentContext.h"
#include "StepInput.h"
#include "winnav/agents/RuleAgents.h"
#include "winnav/core/Error.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/eval/TaskData.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/features/ObjectCategories.h"
#include "winnav/features/SemanticSensor.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/JsonReader.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/models/StateDict.h"
#include "winnav/sim/BatchEnv.h"
#include "winnav/text/Tokenizer.h"
#include "winnav/train/AgentTrainer.h"
#include "winnav/world/Augment.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::train {
namespace {

RunOverrides taskOverride(io::Task task) {
  RunOverrides o;
  o.task = task;
  return o;
}
namespace fs = std::filesystem;

class ReverieAgentFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    world::WorldConfig c = world::WorldConfig::forHouses(4, 31);
    c.r2rPathsPerHouse = 8;
    c.reveriePerHouse = 40;
    test::makeTrainTestWorld(root(), c, features(), vocab(), true);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path root() { return dir_->path() / "w"; }
  static fs::path features() { return dir_->path() / "sem.hdf5"; }
  static fs::path vocab() { return dir_->path() / "vocab.txt"; }
  static AgentTrainConfig tiny(const std::string& agent) {
    AgentTrainConfig c;
    c.task = io::Task::kReverie;
    c.agent = models::parseAgentKind(agent);
    c.features = features();
    c.vocab = vocab();
    c.iterations = 4;
    c.validateEvery = 2;
    c.maxEvalEpisodes = 12;
    c.seed = 3;
    return c;
  }
  static test::TempDir* dir_;
};
test::TempDir* ReverieAgentFiles::dir_ = nullptr;

TEST_F(ReverieAgentFiles, ObjectTokensListTheViewpointsObjectsLargestBoxFirst) {
  const detail::AgentContext c = detail::loadAgentContext(root(), tiny("tdstp"), {});
  const detail::AgentSplit split = detail::loadAgentSplit(c, "train", 0);
  ASSERT_TRUE(split.task.objects.has_value());
  // One batch of episodes, each standing where its goal object is visible: their objects as
  // tokens.
  std::vector<sim::Episode> atGoal;
  std::vector<size_t> index;
  for (size_t i = 0; i < split.task.episodes.size() && atGoal.size() < 16; i += 3) {
    sim::Episode ep = split.task.episodes[i];
    ep.start = split.task.objects->goalNodes(ep.scanIndex, *ep.objId).front();
    atGoal.push_back(ep);
    index.push_back(i);
  }
  std::vector<const sim::Episode*> eps;
  std::vector<detail::ItemFrame> frames;
  for (const sim::Episode& ep : atGoal) {
    eps.push_back(&ep);
    const graph::NavGraph& g = split.task.graphs.graph(ep.scanIndex);
    frames.push_back({&g, g.position(ep.start), 0.0, ep.scanIndex});
  }
  sim::EnvConfig ec;
  ec.batchSize = static_cast<int32_t>(eps.size());
  sim::BatchEnv env(split.task.graphs, *split.task.tables, ec);
  env.reset(eps);
  models::NavStepInput in;
  std::vector<std::vector<int64_t>> ids;
  constexpr int32_t kMax = 4;
  std::vector<const std::vector<int64_t>*> instructions;
  std::vector<std::set<std::string>> instructionWords;
  for (size_t k = 0; k < eps.size(); ++k) {
    const sim::Episode* ep = eps[k];
    instructions.push_back(&split.ids[index[k]]);
    const std::string& text = split.task.episodes.records()[ep->record].instructions[ep->instruction];
    const auto w = text::basicTokenize(text);
    instructionWords.emplace_back(w.begin(), w.end());
  }
  detail::fillObjectTokens(in, env.observation(), frames, *split.task.objects, split.objectWords, kMax, instructions,
                           ids);
  const features::ObjectCategories categories(root());
  int64_t seenAny = 0, capped = 0, mentionedAny = 0;
  for (size_t b = 0; b < eps.size(); ++b) {
    const auto& seen = split.task.objects->seenObjects(eps[b]->scanIndex, eps[b]->start);
    const size_t expected = std::min<size_t>(seen.size(), kMax);
    ASSERT_EQ(ids[b].size(), expected);
    seenAny += expected > 0 ? 1 : 0;
    capped += seen.size() > kMax ? 1 : 0;
    // The mask marks exactly the listed objects; the largest boxes come first.
    for (int64_t k = 0; k < in.objMask.size(1); ++k) {
      EXPECT_EQ(in.objMask[static_cast<int64_t>(b)][k].item<bool>(), static_cast<size_t>(k) < expected);
    }
    double previous = 2.0;
    const features::ScanObjectCategories scan = categories.scan(split.task.graphs.graph(eps[b]->scanIndex).scan());
    for (size_t k = 0; k < ids[b].size(); ++k) {
      const auto it = std::find_if(seen.begin(), seen.end(), [&](const sim::SeenObject& o) { return o.objId == ids[b][k]; });
      ASSERT_NE(it, seen.end());
      EXPECT_LE(it->area(), previous + 1e-12);
      previous = it->area();
      const auto row = in.objFeat[static_cast<int64_t>(b)][static_cast<int64_t>(k)];
      const int32_t category = scan.of(it->objId, it->name, "test");
      EXPECT_EQ(row.narrow(0, 0, models::NavAgentOptions::kObjectCategories).argmax().item<int64_t>(), category);
      EXPECT_NEAR(row[models::NavAgentOptions::kObjectCategories].item<double>(), it->area(), 1e-6);
      // The name's word pieces, never its id.
      EXPECT_NE(in.objName[static_cast<int64_t>(b)][static_cast<int64_t>(k)][0].item<int64_t>(), 0);
      // How much of the name the instruction holds: all of it, or none.
      std::string name = it->name;
      std::replace(name.begin(), name.end(), '#', ' ');
      const auto nameWords = text::basicTokenize(name);
      const size_t inInstruction = static_cast<size_t>(std::count_if(
          nameWords.begin(), nameWords.end(), [&](const std::string& w) { return instructionWords[b].count(w) > 0; }));
      const double share = row[models::NavAgentOptions::kObjectNameMention].item<double>();
      if (inInstruction == nameWords.size()) EXPECT_DOUBLE_EQ(share, 1.0) << name;
      if (inInstruction == 0) EXPECT_DOUBLE_EQ(share, 0.0) << name;
      mentionedAny += share == 1.0 ? 1 : 0;
    }
  }
  EXPECT_GT(seenAny, 0);
  EXPECT_GT(mentionedAny, 0);
  std::printf("%lld of %zu goal viewpoints see objects, %lld more than %d; %lld objects named by the instruction\n",
              static_cast<long long>(seenAny), eps.size(), static_cast<long long>(capped), kMax,
              static_cast<long long>(mentionedAny));
}

TEST_F(ReverieAgentFiles, TinyRunGroundsBetterThanTheRandomAgent) {
  AgentTrainConfig c = tiny("tdstp");
  c.iterations = 160;
  c.validateEvery = 80;
  c.maxEvalEpisodes = 20;
  c.lr = 1e-3;
  c.warmup = 30;
  const fs::path run = dir_->path() / "il";
  const AgentTrainReport r = trainAgent(root(), run, c, false);
  EXPECT_EQ(r.valUnseen.task, io::Task::kReverie);
  // The grounding loss is logged and falls.
  std::ifstream log(run / "log.jsonl");
  std::vector<double> grounding;
  for (std::string line; std::getline(log, line);) {
    const io::Json j = io::Json::parse(line);
    if (j.contains("train")) grounding.push_back(j["train"].at("grounding").get<double>());
  }
  ASSERT_EQ(grounding.size(), 160u);
  auto mean = [&](size_t from, size_t to) {
    double s = 0;
    for (size_t i = from; i < to; ++i) s += grounding[i];
    return s / static_cast<double>(to - from);
  };
  EXPECT_LT(mean(130, 160), mean(0, 30));
  const eval::TaskData data = eval::TaskData::load(root(), io::Task::kReverie, "train");
  const auto randomPreds = agents::runRuleAgent(agents::RuleAgent::kRandom, data, 3);
  const eval::EvalReport random = eval::evaluate(data.episodes, data.graphs, randomPreds, &*data.objects, "random");
  auto metric = [](const std::vector<std::pair<std::string, double>>& s, const std::string& key) {
    for (const auto& [k, v] : s) {
      if (k == key) return v;
    }
    ADD_FAILURE() << key;
    return 0.0;
  };
  const AgentScores trained = scoreTrainedAgent(root(), run, "train");
  std::printf("tiny REVERIE run on train: SR %.1f RGS %.1f (biggest box %.1f); random SR %.1f RGS %.1f\n",
              trained.get("sr"), trained.get("rgs"), trained.get("rgs_biggest"), metric(random.summary(), "sr"),
              metric(random.summary(), "rgs"));
  EXPECT_GE(trained.get("rgs"), metric(random.summary(), "rgs") + 10.0);
  EXPECT_GE(trained.get("sr"), metric(random.summary(), "sr") + 10.0);
  // The submission: the leaderboard's schema, predObjId an int of an object the stop viewpoint
  // sees (or -1 where it sees none), and the file scores as the run did.
  const auto preds = runTrainedAgent(root(), run, "val_unseen", taskOverride(io::Task::kReverie));
  const eval::TaskData val = eval::TaskData::load(root(), io::Task::kReverie, "val_unseen");
  const fs::path file = dir_->path() / "reverie_submission.json";
  eval::writeSubmission(file, preds, val.episodes, val.graphs);
  const io::Json j = io::readJsonFile(file);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), val.episodes.size());
  for (size_t i = 0; i < j.size(); ++i) {
    ASSERT_TRUE(j[i].at("instr_id").is_string());
    ASSERT_TRUE(j[i].at("predObjId").is_number_integer());
    ASSERT_TRUE(j[i].at("trajectory").is_array());
    for (const auto& point : j[i]["trajectory"]) {
      ASSERT_TRUE(point.is_array() && point.size() == 3 && point[0].is_string() && point[1].is_number() &&
                  point[2].is_number());
    }
    const sim::Episode& ep = val.episodes[*val.episodes.find(j[i]["instr_id"].get<std::string>())];
    const graph::NavGraph& g = val.graphs.graph(ep.scanIndex);
    const graph::NodeId last = *g.find(j[i]["trajectory"].back()[0].get<std::string>());
    const auto& visible = val.objects->visibleObjects(ep.scanIndex, last);
    const int64_t picked = j[i]["predObjId"].get<int64_t>();
    if (visible.empty()) {
      EXPECT_EQ(picked, -1);
    } else {
      EXPECT_NE(std::find(visible.begin(), visible.end(), picked), visible.end()) << ep.instrId;
    }
  }
  const auto back = eval::readSubmission(file);
  const eval::EvalReport fromFile = eval::evaluate(val.episodes, val.graphs, back, &*val.objects, file.string());
  const eval::EvalReport direct = eval::evaluate(val.episodes, val.graphs, preds, &*val.objects, "direct");
  EXPECT_DOUBLE_EQ(metric(fromFile.summary(), "rgs"), metric(direct.summary(), "rgs"));
  EXPECT_DOUBLE_EQ(metric(fromFile.summary(), "rgspl"), metric(direct.summary(), "rgspl"));
}

TEST_F(ReverieAgentFiles, AStopWhereNothingIsVisibleGivesNoObjectAndACleanScore) {
  // A copy of the world whose viewpoints see nothing except where a goal object is visible.
  const fs::path bare = dir_->path() / "bare";
  fs::copy(root(), bare, fs::copy_options::recursive);
  const io::DatasetPaths paths = io::DatasetPaths::open(bare);
  std::set<std::string> goalFiles;
  for (const char* split : {"train", "val_seen", "val_unseen"}) {
    const eval::TaskData full = eval::TaskData::load(bare, io::Task::kReverie, split);
    for (const sim::Episode& ep : full.episodes.episodes()) {
      const graph::NavGraph& g = full.graphs.graph(ep.scanIndex);
      for (graph::NodeId n : full.objects->goalNodes(ep.scanIndex, *ep.objId)) {
        goalFiles.insert(g.scan() + "_" + g.viewpointId(n) + ".json");
      }
    }
  }
  int64_t removed = 0;
  for (const auto& f : fs::directory_iterator(paths.bboxDir())) {
    if (!goalFiles.count(f.path().filename().string())) removed += fs::remove(f.path()) ? 1 : 0;
  }
  ASSERT_GT(removed, 0);
  const AgentTrainConfig c = tiny("vlnbert");
  const fs::path run = dir_->path() / "bare_run";
  trainAgent(bare, run, c, false);
  const auto preds = runTrainedAgent(bare, run, "val_unseen");
  const eval::TaskData val = eval::TaskData::load(bare, io::Task::kReverie, "val_unseen");
  int64_t none = 0;
  for (size_t i = 0; i < preds.size(); ++i) {
    ASSERT_TRUE(preds[i].predObjId.has_value());
    const sim::Episode& ep = val.episodes[i];
    const graph::NavGraph& g = val.graphs.graph(ep.scanIndex);
    const graph::NodeId last = *g.find(preds[i].trajectory.back().viewpoint);
    if (val.objects->visibleObjects(ep.scanIndex, last).empty()) {
      EXPECT_EQ(*preds[i].predObjId, -1);
      ++none;
    }
  }
  EXPECT_GT(none, 0);
  const eval::EvalReport report = eval::evaluate(val.episodes, val.graphs, preds, &*val.objects, "bare");
  for (const auto& [key, value] : report.summary()) EXPECT_TRUE(std::isfinite(value)) << key;
}

TEST_F(ReverieAgentFiles, AnR2RModelStartsAReverieOneAndOtherShapesAreRefused) {
  AgentTrainConfig r2r = tiny("tdstp");
  r2r.task = io::Task::kR2R;
  r2r.iterations = 2;
  const fs::path base = dir_->path() / "r2r_base";
  trainAgent(root(), base, r2r, false);
  AgentTrainConfig c = tiny("tdstp");
  c.iterations = 1;
  c.init = base / "last.pt";
  c.lr = 1e-12;  // one step that moves nothing measurably: the text encoder stays the R2R one
  const fs::path run = dir_->path() / "from_r2r";
  trainAgent(root(), run, c, false);
  // The R2R archive lacks the object parameters: they start fresh, every shared tensor is copied.
  const models::NamedTensors a = models::readModuleArchive(base / "last.pt");
  const models::NamedTensors b = models::readModuleArchive(run / "last.pt");
  size_t shared = 0, objectOnly = 0;
  for (const auto& [name, tensor] : b) {
    const auto it = std::find_if(a.begin(), a.end(), [&](const auto& p) { return p.first == name; });
    if (it == a.end()) {
      EXPECT_TRUE(name.rfind("obj_", 0) == 0 || name.rfind("ground_head.", 0) == 0) << name;
      ++objectOnly;
    } else if (name.find("words.weight") != std::string::npos) {
      EXPECT_TRUE(torch::allclose(it->second, tensor, 1e-5, 1e-6)) << name;
      ++shared;
    }
  }
  EXPECT_EQ(shared, 1u);
  EXPECT_GT(objectOnly, 0u);
  // Another agent kind's model has tensors this one has no place for.
  AgentTrainConfig other = tiny("vlnbert");
  other.task = io::Task::kR2R;
  other.iterations = 1;
  const fs::path vb = dir_->path() / "vlnbert_base";
  trainAgent(root(), vb, other, false);
  AgentTrainConfig wrong = tiny("tdstp");
  wrong.init = vb / "last.pt";
  const std::string wrongKind = test::errorMessage([&] { trainAgent(root(), dir_->path() / "wrong", wrong, false); });
  EXPECT_NE(wrongKind.find("last.pt"), std::string::npos) << wrongKind;
  EXPECT_NE(wrongKind.find("tensor"), std::string::npos) << wrongKind;
  // A REVERIE run scores only as a REVERIE run.
  const std::string wrongTask =
      test::errorMessage([&] { runTrainedAgent(root(), run, "val_unseen", taskOverride(io::Task::kR2R)); });
  EXPECT_NE(wrongTask.find("trained on reverie"), std::string::npos) << wrongTask;
}

// --stop-needs-mention (RunOverrides::stopNeedsMention): the gated agent decides as the plain
// one until the plain one stops, so the plain trajectory begins the gated one; where the stop
// viewpoint sees no mentioned object the gated agent walks on. An R2R run refuses the gate.
TEST_F(ReverieAgentFiles, TheStopGateSearchesOnAndAnR2RRunRefusesIt) {
  AgentTrainConfig c = tiny("tdstp");
  c.iterations = 6;
  const fs::path run = dir_->path() / "gate";
  trainAgent(root(), run, c, false);
  const auto plain = runTrainedAgent(root(), run, "val_unseen", taskOverride(io::Task::kReverie));
  RunOverrides gate = taskOverride(io::Task::kReverie);
  gate.stopNeedsMention = true;
  const auto gated = runTrainedAgent(root(), run, "val_unseen", gate);
  ASSERT_EQ(plain.size(), gated.size());
  size_t prefix = 0, longer = 0;
  for (size_t i = 0; i < plain.size(); ++i) {
    ASSERT_EQ(plain[i].instrId, gated[i].instrId);
    ASSERT_TRUE(gated[i].predObjId.has_value());
    const auto& p = plain[i].trajectory;
    const auto& g = gated[i].trajectory;
    const bool begins = g.size() >= p.size() && std::equal(p.begin(), p.end(), g.begin(), [](const auto& x, const auto& y) {
                          return x.viewpoint == y.viewpoint;
                        });
    prefix += begins ? 1 : 0;
    longer += begins && g.size() > p.size() ? 1 : 0;
  }
  EXPECT_GE(prefix * 10, plain.size() * 9) << "batched float rounding may flip a rare near-tie, no more";
  EXPECT_GT(longer, 0u);
  const eval::TaskData val = eval::TaskData::load(root(), io::Task::kReverie, "val_unseen");
  const eval::EvalReport report = eval::evaluate(val.episodes, val.graphs, gated, &*val.objects, "gated");
  for (const auto& [key, value] : report.summary()) EXPECT_TRUE(std::isfinite(value)) << key;
  AgentTrainConfig r2r = tiny("tdstp");
  r2r.task = io::Task::kR2R;
  r2r.iterations = 2;
  const fs::path r2rRun = dir_->path() / "gate_r2r";
  trainAgent(root(), r2rRun, r2r, false);
  RunOverrides r2rGate;
  r2rGate.stopNeedsMention = true;
  const std::string refused = test::errorMessage([&] { runTrainedAgent(root(), r2rRun, "val_unseen", r2rGate); });
  EXPECT_NE(refused.find("config.json"), std::string::npos) << refused;
  EXPECT_NE(refused.find("--stop-needs-mention"), std::string::npos) << refused;
}

// Augmented REVERIE items (winnav augment --task reverie) join the train split as REVERIE
// episodes with their goal objects; an item without a goal object, or with one no viewpoint
// sees, and a file of R2R paths are refused by name.
TEST_F(ReverieAgentFiles, AugmentedItemsJoinTheTrainSplitWithTheirGoalObjects) {
  const fs::path augFile = dir_->path() / "raug.json";
  world::AugmentConfig ac;
  ac.task = io::Task::kReverie;
  ac.paths = 30;
  const world::AugmentReport written = world::writeAugmented(root(), ac, augFile);
  ASSERT_GT(written.paths, 10);
  AgentTrainConfig c = tiny("tdstp");
  c.aug = augFile;
  const detail::AgentContext ctx = detail::loadAgentContext(root(), c, {});
  const detail::AgentSplit train = detail::loadTrainSplit(ctx);
  ASSERT_EQ(train.numAugmented(), static_cast<size_t>(written.instructions));
  ASSERT_EQ(train.ids.size(), train.task.episodes.size());
  for (size_t i = train.firstAugmented; i < train.task.episodes.size(); ++i) {
    const sim::Episode& ep = train.task.episodes[i];
    ASSERT_TRUE(ep.objId.has_value()) << ep.instrId;
    const auto& goals = train.task.objects->goalNodes(ep.scanIndex, *ep.objId);
    EXPECT_TRUE(std::binary_search(goals.begin(), goals.end(), ep.goal)) << ep.instrId;
    EXPECT_FALSE(std::binary_search(goals.begin(), goals.end(), ep.start)) << ep.instrId;
  }
  // A short run trains on the mix.
  c.iterations = 2;
  c.validateEvery = 2;
  EXPECT_TRUE(trainAgent(root(), dir_->path() / "raug_run", c, false).finished);

  auto refused = [&](const io::Json& doc, const std::string& name) {
    std::ofstream(dir_->path() / name) << doc.dump();
    c.aug = dir_->path() / name;
    return test::errorMessage([&] { trainAgent(root(), dir_->path() / "raug_bad", c, false); });
  };
  const io::Json good = io::readJsonFile(augFile);
  io::Json noObject = good;
  noObject[2].erase("objId");
  EXPECT_NE(refused(noObject, "noobj.json").find("noobj.json: entry 2: no field 'objId'"), std::string::npos);
  io::Json unseen = good;
  unseen[1]["objId"] = 987654;
  unseen[1]["id"] = std::to_string(unseen[1]["path_id"].get<int64_t>()) + "_987654";
  const std::string m = refused(unseen, "unseen.json");
  EXPECT_NE(m.find("unseen.json: entry 1: field 'objId': 987654 is seen from no viewpoint"), std::string::npos) << m;
  world::AugmentConfig r2r;
  r2r.paths = 10;
  world::writeAugmented(root(), r2r, dir_->path() / "r2raug.json");
  c.aug = dir_->path() / "r2raug.json";
  const std::string wrong = test::errorMessage([&] { trainAgent(root(), dir_->path() / "raug_bad", c, false); });
  EXPECT_NE(wrong.find("an R2R file? read it as --task r2r"), std::string::npos) << wrong;
  EXPECT_FALSE(fs::exists(dir_->path() / "raug_bad" / "last.pt"));
}

}  // namespace
}  // namespace winnav::train
