#include "winnav/eval/Reward.h"

#include <cmath>

namespace winnav::eval {

double stepReward(const RewardInput& in, const RewardConfig& c) {
  if (in.stopped) {
    return in.distanceAfterM < c.successRadiusM ? c.stopSuccess + c.stopSuccess * in.ndtwAfter : -c.stopSuccess;
  }
  const double delta = in.distanceAfterM - in.distanceBeforeM;
  const double shaping = in.ndtwAfter - in.ndtwBefore;
  if (std::abs(delta) < 1e-3) return shaping;  // unchanged: no progress either way
  double r = (delta < 0 ? 1.0 : -1.0) + shaping;
  if (delta > 0 && in.distanceBeforeM <= c.nearGoalM) r -= 2.0 * (1.0 - in.distanceBeforeM);
  return r;
}

}  // namespace winnav::eval
