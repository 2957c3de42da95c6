// Locality Predictor training on a small generated world with semantic features: a seeded tiny
// run beats the prior-only reference on its own training data, a run resumed after its first
// epoch continues exactly as an uninterrupted one, a run started from another's weights (--init)
// begins where that one ended, and bad input is refused with the file named.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <fstream>

#include "../TestUtil.h"
#include "winnav/core/Error.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/features/SemanticSensor.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/JsonReader.h"
#include "winnav/models/StateDict.h"
#include "winnav/train/LocalityTrainer.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::train {
namespace {
namespace fs = std::filesystem;

class LocalityTrainerFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    world::WorldConfig c = world::WorldConfig::forHouses(4, 17);
    c.r2rPathsPerHouse = 8;
    c.reveriePerHouse = 1;
    world::generateWorld(root(), c);
    const auto store = features::buildSemanticFeatures(root(), features::SemanticConfig{});
    features::writeHdf5(*store, features());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path root() { return dir_->path() / "w"; }
  static fs::path features() { return dir_->path() / "sem.hdf5"; }
  static LocalityTrainConfig tiny() {
    LocalityTrainConfig c;
    c.epochs = 30;
    c.lr = 3e-3;
    c.batchSize = 8;
    c.mapChannels = 16;
    c.decoderDim = 64;
    c.hiddenDim = 64;
    c.patience = 30;
    c.seed = 3;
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
test::TempDir* LocalityTrainerFiles::dir_ = nullptr;

TEST_F(LocalityTrainerFiles, TinyRunBeatsThePriorOnItsTrainingData) {
  const fs::path run = dir_->path() / "run";
  const LocalityEvalReport val = trainLocalityPredictor(root(), features(), run, tiny(), false);
  for (const char* f : {"config.json", "log.jsonl", "best.pt", "last.pt", "last.optim.pt", "last.json"}) {
    EXPECT_TRUE(fs::exists(run / f)) << f;
  }
  EXPECT_EQ(logLines(run).size(), 30u);
  EXPECT_EQ(val.split, "val_unseen");
  EXPECT_GT(val.steps, 0);
  const LocalityEvalReport train = evaluateLocalityPredictor(root(), run, "train");
  std::printf("train: predictor mIoU %.3f hidden %.3f; prior mIoU %.3f hidden %.3f; visible mIoU %.3f\n",
              train.predictor.meanIoU, train.predictor.hiddenAccuracy, train.priorOnly.meanIoU,
              train.priorOnly.hiddenAccuracy, train.visibleOnly.meanIoU);
  EXPECT_GT(train.predictor.meanIoU, train.priorOnly.meanIoU);
  EXPECT_GT(train.predictor.hiddenAccuracy, train.priorOnly.hiddenAccuracy);
  EXPECT_GT(train.predictor.accuracy, train.priorOnly.accuracy);
  EXPECT_GT(train.predictor.hiddenCells, 0);
  // Ring by ring (locality eval's second table): the rings partition the scored cells, so
  // their counts add up and their accuracies average, weighted, to the whole map's. Every
  // cell of a procedural map is known (outside every room is "none"), and the agent's own
  // cell is predicted better than the outermost ring.
  const int32_t grid = tiny().grid;
  ASSERT_EQ(train.byRing.size(), static_cast<size_t>(grid / 2 + 1));
  int64_t cells = 0, hidden = 0;
  double correct = 0, priorCorrect = 0;
  for (const LocalityRing& r : train.byRing) {
    EXPECT_EQ(r.slots, train.steps * (r.ring == 0 ? 1 : 8 * r.ring)) << "ring " << r.ring;
    EXPECT_DOUBLE_EQ(r.knownShare(), 1.0) << "ring " << r.ring;
    EXPECT_EQ(r.priorOnly.cells, r.predictor.cells);
    cells += r.predictor.cells;
    hidden += r.predictor.hiddenCells;
    correct += r.predictor.accuracy * static_cast<double>(r.predictor.cells);
    priorCorrect += r.priorOnly.accuracy * static_cast<double>(r.priorOnly.cells);
  }
  EXPECT_EQ(cells, train.predictor.cells);
  EXPECT_EQ(hidden, train.predictor.hiddenCells);
  EXPECT_NEAR(correct / static_cast<double>(cells), train.predictor.accuracy, 1e-9);
  EXPECT_NEAR(priorCorrect / static_cast<double>(cells), train.priorOnly.accuracy, 1e-9);
  EXPECT_GT(train.byRing.front().predictor.accuracy, train.byRing.back().predictor.accuracy);
  const io::Json ringJson = train.toJson().at("by_ring");
  ASSERT_EQ(ringJson.size(), train.byRing.size());
  EXPECT_EQ(ringJson.back().at("predictor").at("cells").get<int64_t>(), train.byRing.back().predictor.cells);
  const io::Json cfg = io::readJsonFile(run / "config.json");
  EXPECT_EQ(cfg.at("feature_dim").get<int64_t>(), features::semanticDim());
  // The picture of one prediction is written.
  const io::DatasetPaths paths = io::DatasetPaths::open(root());
  const std::string scan = io::loadScanList(paths.scanList()).front();
  const std::string vp = io::loadConnectivity(paths.connectivity(scan)).viewpoints.front().id;
  const fs::path png = dir_->path() / "show.png";
  showLocalityPrediction(root(), run, scan, vp, 1.0, png);
  EXPECT_GT(fs::file_size(png), 1000u);
  EXPECT_THROW(showLocalityPrediction(root(), run, scan, "nope", 1.0, png), Error);
}

TEST_F(LocalityTrainerFiles, AResumedRunContinuesLikeAnUninterruptedOne) {
  LocalityTrainConfig c = tiny();
  c.epochs = 2;
  const fs::path whole = dir_->path() / "whole", parts = dir_->path() / "parts";
  trainLocalityPredictor(root(), features(), whole, c, false);
  c.epochs = 1;
  trainLocalityPredictor(root(), features(), parts, c, false);  // "killed" after epoch 1
  c.epochs = 2;
  trainLocalityPredictor(root(), {}, parts, c, true);
  const auto a = logLines(whole), b = logLines(parts);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  for (size_t e = 0; e < 2; ++e) {
    EXPECT_EQ(a[e].at("train_loss").get<double>(), b[e].at("train_loss").get<double>()) << e;
    EXPECT_EQ(a[e].at("val_unseen").at("predictor").dump(), b[e].at("val_unseen").at("predictor").dump()) << e;
  }
}

// --init: at a learning rate too small to move the weights, a run started from a trained
// predictor scores what that predictor scores, and a fresh one does not; a predictor of another
// shape, or no file, is refused naming the file.
TEST_F(LocalityTrainerFiles, AnInitRunStartsFromTheGivenPredictor) {
  LocalityTrainConfig c = tiny();
  c.epochs = 6;
  const fs::path base = dir_->path() / "init_base";
  const LocalityEvalReport trained = trainLocalityPredictor(root(), features(), base, c, false);
  LocalityTrainConfig still = tiny();
  still.epochs = 1;
  still.lr = 1e-12;
  still.weightDecay = 0;
  const LocalityEvalReport fresh = trainLocalityPredictor(root(), features(), dir_->path() / "init_fresh", still, false);
  still.init = base / "best.pt";
  const fs::path tuned = dir_->path() / "init_tuned";
  const LocalityEvalReport started = trainLocalityPredictor(root(), features(), tuned, still, false);
  std::printf("val_unseen mIoU: trained %.3f, started from it %.3f, fresh %.3f\n", trained.predictor.meanIoU,
              started.predictor.meanIoU, fresh.predictor.meanIoU);
  EXPECT_NEAR(started.predictor.meanIoU, trained.predictor.meanIoU, 1e-3);
  EXPECT_NEAR(started.predictor.accuracy, trained.predictor.accuracy, 1e-3);
  // Its weights after the step are the given ones; the fresh run's are not.
  const models::NamedTensors given = models::readModuleArchive(base / "best.pt");
  const models::NamedTensors after = models::readModuleArchive(tuned / "last.pt");
  const models::NamedTensors freshAfter = models::readModuleArchive(dir_->path() / "init_fresh" / "last.pt");
  ASSERT_EQ(given.size(), after.size());
  ASSERT_EQ(given.size(), freshAfter.size());
  size_t same = 0, freshSame = 0;
  for (size_t k = 0; k < given.size(); ++k) {
    ASSERT_EQ(given[k].first, after[k].first);
    same += torch::allclose(given[k].second, after[k].second, 0, 1e-6) ? 1 : 0;
    freshSame += torch::allclose(given[k].second, freshAfter[k].second, 0, 1e-6) ? 1 : 0;
  }
  EXPECT_EQ(same, given.size());
  EXPECT_LT(freshSame, given.size() / 2);
  EXPECT_EQ(io::readJsonFile(tuned / "config.json").at("train").at("init").get<std::string>(),
            (base / "best.pt").string());
  // Another shape: the file and the tensor are named.
  LocalityTrainConfig wide = still;
  wide.hiddenDim = 32;
  const std::string shape =
      test::errorMessage([&] { trainLocalityPredictor(root(), features(), dir_->path() / "init_wide", wide, false); });
  EXPECT_NE(shape.find("best.pt"), std::string::npos) << shape;
  EXPECT_NE(shape.find("has shape"), std::string::npos) << shape;
  LocalityTrainConfig missing = still;
  missing.init = dir_->path() / "nope.pt";
  const std::string none = test::errorMessage(
      [&] { trainLocalityPredictor(root(), features(), dir_->path() / "init_none", missing, false); });
  EXPECT_NE(none.find("nope.pt: missing"), std::string::npos) << none;
  // Runs from before --init read as fresh starts.
  io::Json j = tiny().toJson();
  j.erase("init");
  EXPECT_TRUE(LocalityTrainConfig::fromJson(j, "x.json").init.empty());
}

TEST_F(LocalityTrainerFiles, BadInputIsRefusedNamingTheFile) {
  const fs::path run = dir_->path() / "bad";
  const std::string missing = (dir_->path() / "nope.hdf5").string();
  EXPECT_NE(test::errorMessage([&] { trainLocalityPredictor(root(), missing, run, tiny(), false); }).find(missing),
            std::string::npos);
  // A store without depth summaries cannot be projected.
  const fs::path flat = dir_->path() / "flat.hdf5";
  test::writeWithoutDepth(features(), flat);
  EXPECT_NE(test::errorMessage([&] { trainLocalityPredictor(root(), flat, run, tiny(), false); }).find("depth"),
            std::string::npos);
  // Resuming or evaluating a folder that holds no run names its config.json.
  EXPECT_NE(test::errorMessage([&] { evaluateLocalityPredictor(root(), dir_->path() / "empty", "val_unseen"); })
                .find("config.json"),
            std::string::npos);
  LocalityTrainConfig odd = tiny();
  odd.grid = 4;
  EXPECT_THROW(odd.validate(), Error);
  EXPECT_THROW(LocalityTrainConfig::fromJson(io::Json::parse(R"({"grid": 5})"), "x.json"), Error);
  // The label rule came after the first runs: a config.json without it reads as "nearest", and
  // an unknown rule is named.
  LocalityTrainConfig extent = tiny();
  extent.labels = knowledge::LabelRule::kExtent;
  io::Json j = extent.toJson();
  EXPECT_EQ(j["labels"], "extent");
  EXPECT_EQ(LocalityTrainConfig::fromJson(j, "x.json").labels, knowledge::LabelRule::kExtent);
  j.erase("labels");
  EXPECT_EQ(LocalityTrainConfig::fromJson(j, "x.json").labels, knowledge::LabelRule::kNearest);
  j["labels"] = "walls";
  EXPECT_NE(test::errorMessage([&] { LocalityTrainConfig::fromJson(j, "x.json"); }).find("walls"), std::string::npos);
}

}  // namespace
}  // namespace winnav::train
