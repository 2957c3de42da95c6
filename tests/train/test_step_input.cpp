// The step-input adapter of the agent trainer (src/train/StepInput.h): the egocentric map moved
// onto the scene grid lands where the agent's pose says, and a room straight ahead raises the
// room prior of the candidate facing it and not of the one behind; the REVERIE stop gate keeps a
// stop only where a seen object is mentioned.
#include <gtest/gtest.h>

#include "../TestUtil.h"
#include "StepInput.h"
#include "winnav/core/Angles.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/graph/NavGraph.h"

namespace winnav::train::detail {
namespace {

// A 3x3 egocentric map of 1 m cells with one known cell of class `cls` at (row, col); every
// other cell is unknown (no probability mass).
std::vector<float> oneCell(int32_t row, int32_t col, int64_t cls) {
  std::vector<float> m(9 * kMapClasses, 0.0f);
  m[(row * 3 + col) * kMapClasses + cls] = 1.0f;
  return m;
}

TEST(SceneMap, AMapSeenAtAHeadingLandsOnTheCellsThePosePredicts) {
  const EgoGrid ego{3, 1.0};
  const SceneGrid scene{5, 1.0};  // cell i·5 + j at x = i − 2, y = j − 2 from the start
  const graph::Vec3 start{0, 0, 0};
  const int64_t kitchen = roomTypeIndex("k");
  auto cellOf = [&](const torch::Tensor& map) {
    std::vector<int64_t> hit;
    for (int64_t k = 0; k < scene.cells(); ++k) {
      if (map[0][k].sum().item<float>() > 0) hit.push_back(k);
    }
    return hit;
  };
  // Facing +y (heading 0), the cell ahead lies at (0, 1): i = 2, j = 3.
  {
    SceneMapAccumulator acc(1, ego, scene);
    acc.add(0, {0, 0, 0}, 0.0, start, oneCell(0, 1, kitchen).data());
    EXPECT_EQ(cellOf(acc.map({-1})), std::vector<int64_t>{13});
  }
  // Facing +x (heading 90°), ahead is (1, 0) and the left cell is +y: (0, 1).
  {
    SceneMapAccumulator acc(1, ego, scene);
    acc.add(0, {0, 0, 0}, kPi / 2, start, oneCell(0, 1, kitchen).data());
    EXPECT_EQ(cellOf(acc.map({-1})), std::vector<int64_t>{17});
    SceneMapAccumulator left(1, ego, scene);
    left.add(0, {0, 0, 0}, kPi / 2, start, oneCell(1, 0, kitchen).data());
    EXPECT_EQ(cellOf(left.map({-1})), std::vector<int64_t>{13});
  }
  // Standing at (2, 0) facing −y (heading 180°), ahead is (2, −1): i = 4, j = 1. Two sightings
  // of the same cell are averaged, with the instructed room's probability and log(1 + count).
  {
    SceneMapAccumulator acc(1, ego, scene);
    acc.add(0, {2, 0, 0}, kPi, start, oneCell(0, 1, kitchen).data());
    std::vector<float> half = oneCell(0, 1, kitchen);
    half[(0 * 3 + 1) * kMapClasses + kitchen] = 0.5f;
    half[(0 * 3 + 1) * kMapClasses + kNoneClass] = 0.5f;
    acc.add(0, {2, 0, 0}, kPi, start, half.data());
    const torch::Tensor map = acc.map({static_cast<int32_t>(kitchen)});
    ASSERT_EQ(cellOf(map), std::vector<int64_t>{21});
    EXPECT_FLOAT_EQ(map[0][21][kitchen].item<float>(), 0.75f);
    EXPECT_FLOAT_EQ(map[0][21][kNoneClass].item<float>(), 0.25f);
    EXPECT_FLOAT_EQ(map[0][21][kMapClasses].item<float>(), 0.75f);  // the instructed room
    EXPECT_FLOAT_EQ(map[0][21][kMapClasses + 1].item<float>(), std::log1p(2.0f));
  }
}

TEST(ViewRooms, ARoomStraightAheadRaisesThePriorOfTheCandidateFacingIt) {
  // The agent at a (0, 0) facing +y; candidate b ahead at (0, 2), candidate c behind at (0, −2).
  const graph::NavGraph g =
      graph::NavGraph::build(test::makeScan("s", {{"a", 0, 0, 0}, {"b", 0, 2, 0}, {"c", 0, -2, 0}}, {{0, 1}, {0, 2}}));
  sim::BatchObservation obs;
  obs.batchSize = 1;
  obs.maxCandidates = 2;
  obs.active = {1};
  obs.node = {0};
  obs.headingRad = {0.0f};
  obs.elevationRad = {0.0f};
  obs.numCandidates = {2};
  obs.candNode = {1, 2};
  obs.candHeadingRad = {0.0f, static_cast<float>(kPi)};
  obs.candElevationRad = {0.0f, 0.0f};
  obs.candPointId = {12, 18};
  const std::vector<ItemFrame> frames{{&g, {0, 0, 0}, 0.0}};
  // A 5x5 map of 0.5 m cells: a bedroom in the two rows ahead, "none" elsewhere.
  const EgoGrid grid{5, 0.5};
  const int32_t bedroom = roomTypeIndex("b");
  torch::Tensor ego = torch::zeros({1, grid.cells(), kMapClasses});
  for (int32_t r = 0; r < 5; ++r) {
    for (int32_t c = 0; c < 5; ++c) ego[0][r * 5 + c][r < 2 ? bedroom : kNoneClass] = 1.0f;
  }
  torch::Tensor viewRoom;
  const torch::Tensor prior = fillViewRooms(viewRoom, obs, frames, ego, EgoSectors(grid), 2, {bedroom});
  ASSERT_EQ(prior.sizes(), (c10::IntArrayRef{1, 1 + 2 + 36}));
  EXPECT_FLOAT_EQ(prior[0][1].item<float>(), 1.0f);  // b, straight ahead
  EXPECT_FLOAT_EQ(prior[0][2].item<float>(), 0.0f);  // c, behind
  EXPECT_FLOAT_EQ(prior[0][0].item<float>(), 0.0f);  // stop: the agent's own cell is "none"
  EXPECT_FLOAT_EQ(prior[0][5].item<float>(), 1.0f);  // not an action: no prior
  // The candidate's room features: the sector's distribution, the prior, direction, distance.
  EXPECT_FLOAT_EQ(viewRoom[0][1][bedroom].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(viewRoom[0][2][kNoneClass].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(viewRoom[0][1][kMapClasses].item<float>(), 1.0f);
  EXPECT_NEAR(viewRoom[0][2][kMapClasses + 1].item<float>(), -1.0f, 1e-6);  // cos of 180°
  EXPECT_NEAR(viewRoom[0][1][kMapClasses + 3].item<float>(), 2.0f / 3.0f, 1e-6);
  // No room named: every prior stays 1.
  const torch::Tensor none = fillViewRooms(viewRoom, obs, frames, ego, EgoSectors(grid), 2, {-1});
  EXPECT_TRUE(torch::all(none == 1.0f).item<bool>());
}

// The REVERIE stop gate: an item keeps its stop only where a real (unpadded) object token has at
// least half of its name's or its category's word pieces in the instruction, or where it has
// no other action.
TEST(StopGate, ClearsTheStopWhereNoSeenObjectIsMentioned) {
  constexpr int64_t kName = models::NavAgentOptions::kObjectNameMention;
  constexpr int64_t kCategory = models::NavAgentOptions::kObjectCategoryMention;
  models::NavStepInput in;
  in.obsAction = torch::ones({4, 3}, torch::kBool);
  in.obsAction[3][1] = false;
  in.obsAction[3][2] = false;
  in.objFeat = torch::zeros({4, 2, models::NavAgentOptions::objectFeatureDim()});
  in.objMask = torch::ones({4, 2}, torch::kBool);
  in.objFeat[0][1][kName] = 1.0f;      // item 0: its name is in the instruction
  in.objFeat[1][0][kName] = 1.0f;      // item 1: only a padded token is mentioned,
  in.objMask[1][0] = false;
  in.objFeat[1][1][kName] = 0.3f;      // and a real one too little
  in.objFeat[2][1][kCategory] = 0.5f;  // item 2: its category is
  const int64_t gated = maskStopsWithoutMention(in);  // item 3: nothing, but nothing else to do
  EXPECT_EQ(gated, 1);
  const auto act = in.obsAction.accessor<bool, 2>();
  EXPECT_TRUE(act[0][0]);
  EXPECT_FALSE(act[1][0]);
  EXPECT_TRUE(act[2][0]);
  EXPECT_TRUE(act[3][0]);
  for (int64_t i = 0; i < 3; ++i) EXPECT_TRUE(act[i][1] && act[i][2]) << "moves stay possible";
  // No object tokens at all (K = 0): every stop with a move beside it goes.
  models::NavStepInput none;
  none.obsAction = torch::ones({2, 2}, torch::kBool);
  none.objFeat = torch::zeros({2, 0, models::NavAgentOptions::objectFeatureDim()});
  none.objMask = torch::zeros({2, 0}, torch::kBool);
  EXPECT_EQ(maskStopsWithoutMention(none), 2);
  EXPECT_FALSE(none.obsAction[0][0].item<bool>());
  EXPECT_FALSE(none.obsAction[1][0].item<bool>());
}

}  // namespace
}  // namespace winnav::train::detail
