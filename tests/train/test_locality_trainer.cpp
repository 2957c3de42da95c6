// Locality Predictor training on a small generated world with semantic features: a seeded tiny
// run beats the prior-only reference on its own training data, a run resumed after its first
// epoch continues exactly as an uninterrupted one, and bad input is refused with the file named.
#include <gtest/gtest.h>

#include <fstream>

#include "../TestUtil.h"
#include "winnav/core/Error.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/features/SemanticSensor.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/JsonReader.h"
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
