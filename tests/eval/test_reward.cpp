// The A2C step reward (TD-STP's, anchors 2.5): stop success and failure, progress, the near-goal
// penalty, nDTW shaping, and an unchanged distance, where the reference code raises.
#include <gtest/gtest.h>

#include <cmath>

#include "winnav/eval/Reward.h"

namespace winnav::eval {
namespace {

TEST(Reward, StopMovesAndTheUnchangedDistance) {
  EXPECT_DOUBLE_EQ(stepReward({true, 4.0, 2.0, 0.5, 0.5}), 2.0 + 2.0 * 0.5);  // success, nDTW 0.5
  EXPECT_DOUBLE_EQ(stepReward({true, 4.0, 3.0, 0.5, 0.5}), -2.0);             // 3 m is not < 3 m
  EXPECT_DOUBLE_EQ(stepReward({false, 5.0, 3.0, 0.4, 0.6}), 1.0 + 0.2);      // closer
  EXPECT_DOUBLE_EQ(stepReward({false, 3.0, 5.0, 0.6, 0.4}), -1.0 - 0.2);     // further
  EXPECT_DOUBLE_EQ(stepReward({false, 0.5, 2.0, 0.9, 0.8}), -1.0 - 0.1 - 2.0 * 0.5);  // left the goal
  // Unchanged distance (e.g. a sideways step around the goal): no crash, only the shaping.
  const double r = stepReward({false, 4.0, 4.0, 0.3, 0.35});
  EXPECT_TRUE(std::isfinite(r));
  EXPECT_NEAR(r, 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(stepReward({false, 4.0, 4.0005, 0.3, 0.3}), 0.0);
}

}  // namespace
}  // namespace winnav::eval
