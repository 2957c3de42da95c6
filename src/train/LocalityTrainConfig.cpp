#include "winnav/train/LocalityTrainConfig.h"

#include "winnav/io/ConfigJson.h"

namespace winnav::train {

void LocalityTrainConfig::validate() const {
  validateFields(*this, "locality train");
  WINNAV_CHECK(grid % 2 == 1, "locality train: grid must be odd (the agent needs a centre cell), got ", grid);
}

io::Json LocalityTrainConfig::toJson() const { return io::configToJson(*this); }

LocalityTrainConfig LocalityTrainConfig::fromJson(const io::Json& j, const std::string& file) {
  return io::readValidatedConfig<LocalityTrainConfig>(j, file);
}

}  // namespace winnav::train
