#include "winnav/train/AgentTrainConfig.h"

#include "winnav/io/ConfigJson.h"

namespace winnav::train {

void AgentTrainConfig::validate() const {
  validateFields(*this, "train");
  WINNAV_CHECK(ilWeight > 0 || rlWeight > 0 || historyTeacherWeight > 0,
               "train: ilWeight, rlWeight and historyTeacherWeight are all 0: nothing to learn from");
}

io::Json AgentTrainConfig::toJson() const { return io::configToJson(*this); }

AgentTrainConfig AgentTrainConfig::fromJson(const io::Json& j, const std::string& file) {
  return io::readValidatedConfig<AgentTrainConfig>(j, file);
}

}  // namespace winnav::train
