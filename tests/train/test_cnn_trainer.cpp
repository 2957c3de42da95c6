// The rendered-view CNN: view labels on a hand-built two-room house, and a short seeded training
// run on a tiny generated world (beats chance, round-trips, gives features for every viewpoint).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "winnav/core/Error.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/train/CnnTrainer.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::train {
namespace {
namespace fs = std::filesystem;

// Bedroom [0,4]×[0,4] and kitchen [4,8]×[0,4], a door on x = 4 for y in [1.5, 2.5], a bed in
// the bedroom's lower-left corner. The camera stands in the bedroom at (2, 2).
world::House twoRooms() {
  world::House h;
  h.scan = "twoRooms";
  world::Room bedroom;
  bedroom.id = 0, bedroom.type = "b", bedroom.rect = {0, 0, 4, 4};
  world::Room kitchen;
  kitchen.id = 1, kitchen.type = "k", kitchen.rect = {4, 0, 8, 4};
  h.rooms = {bedroom, kitchen};
  world::Door door;
  door.id = 0, door.roomA = 0, door.roomB = 1, door.x0 = 4, door.x1 = 4, door.y0 = 1.5,
  door.y1 = 2.5;
  h.doors = {door};
  world::Object bed;
  bed.objId = 1, bed.category = "bed", bed.name = "bed", bed.room = 0;
  bed.footprint = {0.2, 0.2, 1.6, 1.8}, bed.z0 = 0, bed.z1 = 0.6;
  h.objects = {bed};
  return h;
}

world::SceneViewpoint cameraAt(double x, double y) {
  world::SceneViewpoint vp;
  vp.id = "vp", vp.x = x, vp.y = y, vp.z = 1.5, vp.floor = 0, vp.room = 0;
  return vp;
}

TEST(CnnLabels, ClassTablesFollowTheDatasetOrder) {
  EXPECT_EQ(roomTypeIndex("a"), 0);
  EXPECT_EQ(roomTypeIndex("r"), 16);  // no "q"
  EXPECT_EQ(roomTypeIndex("Z"), 29);
  EXPECT_EQ(roomTypeIndex("q"), -1);
  EXPECT_EQ(mpcat40Index("void"), 0);
  EXPECT_EQ(mpcat40Index("bed"), 11);
  EXPECT_EQ(mpcat40Index("gym_equipment"), 33);
  EXPECT_EQ(mpcat40Index("unlabeled"), 41);
  EXPECT_EQ(mpcat40Index("spaceship"), -1);
}

TEST(CnnLabels, OwnWallGivesOwnRoomAndOpenDoorGivesNextRoom) {
  const world::House h = twoRooms();
  const world::SceneViewpoint vp = cameraAt(2, 2);
  const int32_t bedroom = roomTypeIndex("b"), kitchen = roomTypeIndex("k");
  EXPECT_EQ(viewRoomClass(h, vp, 12 + 0), bedroom);  // heading 0: +y, own wall
  EXPECT_EQ(viewRoomClass(h, vp, 12 + 3), kitchen);  // heading 90°: +x through the door
  EXPECT_EQ(viewRoomClass(h, vp, 3), kitchen);       // same heading, looking down
  EXPECT_EQ(viewRoomClass(h, vp, 12 + 2), bedroom);  // heading 60°: wall beside the door
  EXPECT_EQ(viewRoomClass(h, vp, 12 + 9), bedroom);  // heading 270°: −x, own wall
  // From the kitchen, the door leads back into the bedroom.
  EXPECT_EQ(viewRoomClass(h, cameraAt(6, 2), 12 + 9), bedroom);
  EXPECT_EQ(viewRoomClass(h, cameraAt(6, 2), 12 + 3), kitchen);
  EXPECT_THROW(viewRoomClass(h, vp, 36), Error);
  // Outside every room: no label.
  EXPECT_EQ(viewRoomClass(h, cameraAt(-3, 2), 12), -1);
}

TEST(CnnLabels, ObjectsInViewAreMultiHot) {
  const world::House h = twoRooms();
  const ViewLabels labels = labelViews(h, cameraAt(2, 2));
  const int32_t bed = mpcat40Index("bed");
  // The bed lies towards heading ~217° (between views 12+7 and 12+8), not behind the camera.
  EXPECT_TRUE(labels.objects[12 + 7][bed] == 1 || labels.objects[12 + 8][bed] == 1);
  EXPECT_EQ(labels.objects[12 + 1][bed], 0);
  EXPECT_EQ(labels.objects[12 + 3][bed], 0);
  int32_t others = 0;
  for (const auto& view : labels.objects) {
    for (int32_t c = 0; c < kNumObjectCategories; ++c) others += c != bed && view[c];
  }
  EXPECT_EQ(others, 0);
  EXPECT_EQ(labels.roomClass[12 + 3], roomTypeIndex("k"));
  EXPECT_EQ(labels.roomClass[24 + 3], roomTypeIndex("k"));
}

TEST(CnnTrainConfig, ValidateRejectsBadFields) {
  EXPECT_NO_THROW(CnnTrainConfig{}.validate());
  CnnTrainConfig c;
  c.epochs = 0;
  EXPECT_THROW(c.validate(), Error);
  c = {};
  c.lr = -1;
  EXPECT_THROW(c.validate(), Error);
  c = {};
  c.viewsPerViewpoint = 13;
  EXPECT_THROW(c.validate(), Error);
  c = {};
  c.imageWidth = 2;
  EXPECT_THROW(c.validate(), Error);
}

// One tiny world and one short training run shared by the integration tests.
class CnnTrainerIntegration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("winnav_cnn_world_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    world::WorldConfig wc = world::WorldConfig::forHouses(4, 3);
    wc.r2rPathsPerHouse = 2;
    wc.valSeenPathsPerHouse = 1;
    wc.reveriePerHouse = 1;
    wc.reverieValSeenPerHouse = 1;
    world::generateWorld(root_, wc);
    CnnTrainConfig config;
    config.epochs = 6;
    config.batchSize = 32;
    config.imageWidth = 40, config.imageHeight = 30;
    config.width = 16, config.featureDim = 32, config.numBlocks = 3;
    config.seed = 5;
    model_ = root_ / "model" / "cnn.pt";
    report_ = trainViewCnn(root_, config, model_, [](const std::string&) { ++lines_; });
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static fs::path root_, model_;
  static CnnEvalReport report_;
  static int64_t lines_;
};
fs::path CnnTrainerIntegration::root_, CnnTrainerIntegration::model_;
CnnEvalReport CnnTrainerIntegration::report_;
int64_t CnnTrainerIntegration::lines_ = 0;

TEST_F(CnnTrainerIntegration, ShortRunBeatsChanceOnItsTrainingViews) {
  const CnnEvalReport train = evaluateViewCnn(root_, model_, "train");
  ASSERT_GT(train.views, 0);
  EXPECT_EQ(train.views, 12 * train.panoramas);
  EXPECT_GT(train.viewRoomMajorityRate, 0);
  EXPECT_GT(train.viewRoomAccuracy, 2 * train.viewRoomMajorityRate)
      << "accuracy " << train.viewRoomAccuracy << ", majority " << train.viewRoomMajorityRate;
  EXPECT_GT(train.objectMap, 0);
  EXPECT_LE(train.objectMap, 1);
  EXPECT_GT(lines_, 2);  // epoch lines and progress bars
}

TEST_F(CnnTrainerIntegration, ModelFilesRoundTrip) {
  for (const char* suffix : {"", ".json", ".curve.csv", ".curve.png"}) {
    EXPECT_TRUE(fs::exists(model_.string() + suffix)) << suffix;
  }
  std::ifstream csv(model_.string() + ".curve.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 7);  // header + 6 epochs
  // The saved model reproduces the report trainViewCnn returned.
  const CnnEvalReport val = evaluateViewCnn(root_, model_, "val_unseen");
  EXPECT_GT(val.views, 0);
  EXPECT_EQ(val.views, report_.views);
  EXPECT_EQ(val.panoramas, report_.panoramas);
  EXPECT_DOUBLE_EQ(val.viewRoomAccuracy, report_.viewRoomAccuracy);
  EXPECT_DOUBLE_EQ(val.panoramaRoomAccuracy, report_.panoramaRoomAccuracy);
  EXPECT_DOUBLE_EQ(val.objectMap, report_.objectMap);
  EXPECT_THROW(evaluateViewCnn(root_, root_ / "missing.pt", "val_unseen"), Error);
}

TEST_F(CnnTrainerIntegration, FeaturesForEveryViewpoint) {
  const std::unique_ptr<features::InMemoryStore> store = buildCnnFeatures(root_, model_);
  ASSERT_EQ(store->dim(), 32);
  const io::DatasetPaths paths = io::DatasetPaths::open(root_);
  size_t expected = 0;
  for (const std::string& scan : io::loadScanList(paths.scanList())) {
    for (const io::ViewpointRecord& vp : io::loadConnectivity(paths.connectivity(scan)).viewpoints) {
      ++expected;
      const std::string key = features::featureKey(scan, vp.id);
      ASSERT_TRUE(store->contains(key)) << key;
      const float* f = store->features(key);
      double sum = 0;
      for (int32_t i = 0; i < 36 * 32; ++i) {
        ASSERT_TRUE(std::isfinite(f[i]));
        sum += f[i];
      }
      EXPECT_GT(sum, 0);
      const float* d = store->depthM(key);
      ASSERT_NE(d, nullptr);
      for (int32_t v = 0; v < 36; ++v) EXPECT_TRUE(std::isfinite(d[v]) && d[v] >= 0);
      EXPECT_GT(d[13], 0);  // a horizon view always sees a wall
    }
  }
  EXPECT_EQ(store->size(), expected);
  EXPECT_GT(benchCnnViewsPerSecond(root_, model_, 64), 0);
}

}  // namespace
}  // namespace winnav::train
