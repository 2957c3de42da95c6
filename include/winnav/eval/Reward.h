#pragma once
/// The step reward of TD-STP / HAMT A2C training (anchors 2.5), with the case the reference
/// code crashes on (an unchanged distance to the goal) handled:
///  - stop: +stopSuccess + stopSuccess·nDTW if the distance to the goal is below the success
///    radius, else −stopSuccess;
///  - move: +1 + ΔnDTW if the distance decreased, −1 + ΔnDTW if it increased, ΔnDTW if it did
///    not change (within 1 mm); and −2·(1 − d_before) more when it increased from within 1 m.
namespace winnav::eval {

struct RewardInput {
  bool stopped = false;
  double distanceBeforeM = 0, distanceAfterM = 0;  ///< shortest-path distance to the goal
  double ndtwBefore = 0, ndtwAfter = 0;            ///< nDTW of the path so far, in [0, 1]
};

struct RewardConfig {
  double successRadiusM = 3.0;
  double stopSuccess = 2.0;
  double nearGoalM = 1.0;
};

double stepReward(const RewardInput& in, const RewardConfig& config = {});

}  // namespace winnav::eval
