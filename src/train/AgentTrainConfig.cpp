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
  const AgentTrainConfig c = io::configFromJson<AgentTrainConfig>(j, io::JsonWhere(file + ": train"));
  try {
    c.validate();
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
  return c;
}

}  // namespace winnav::train
