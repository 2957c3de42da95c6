#include "winnav/train/AgentTrainConfig.h"

#include <algorithm>
#include <cmath>

#include "winnav/io/ConfigJson.h"

namespace winnav::train {

void AgentTrainConfig::validate() const {
  validateFields(*this, "train");
  WINNAV_CHECK(ilWeight > 0 || rlWeight > 0 || historyTeacherWeight > 0,
               "train: ilWeight, rlWeight and historyTeacherWeight are all 0: nothing to learn from");
  WINNAV_CHECK(mapDropout == 0 || models::usesLocality(agent), "train: --map-dropout ", mapDropout, ": agent ",
               models::agentKindName(agent), " reads no locality map (only win-vlnbert and win-stp do)");
}

double AgentTrainConfig::learningRate(int32_t iteration) const {
  const double ramp = warmup > 0 ? std::min(1.0, static_cast<double>(iteration) / warmup) : 1.0;
  const double span = std::max(1, iterations - warmup);
  const double done = std::clamp((iteration - warmup) / span, 0.0, 1.0);
  double factor = 1.0;
  if (lrSchedule == LrSchedule::kLinear) factor = 1.0 - (1.0 - lrFinal) * done;
  if (lrSchedule == LrSchedule::kCosine) factor = lrFinal + (1.0 - lrFinal) * 0.5 * (1.0 + std::cos(M_PI * done));
  return lr * ramp * factor;
}

int32_t AgentTrainConfig::augmentedPerIteration(int32_t perIteration) const {
  if (aug.empty()) return 0;
  return static_cast<int32_t>(std::lround(augRatio * perIteration));
}

io::Json AgentTrainConfig::toJson() const { return io::configToJson(*this); }

AgentTrainConfig AgentTrainConfig::fromJson(const io::Json& j, const std::string& file) {
  return io::readValidatedConfig<AgentTrainConfig>(j, file);
}

}  // namespace winnav::train
