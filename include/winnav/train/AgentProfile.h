#pragma once
/// The model shape of each `--profile` (Profile in train/AgentTrainConfig.h), for the
/// trainer and `winnav bench agent` alike.
#include <cstdint>

#include "winnav/core/Error.h"
#include "winnav/models/NavAgent.h"
#include "winnav/train/AgentTrainConfig.h"

namespace winnav::train {

inline models::NavAgentOptions profileOptions(Profile profile, models::AgentKind kind, int64_t featureDim) {
  switch (profile) {
    case Profile::kSmall:
      return models::NavAgentOptions::small(kind, featureDim);
    case Profile::kMedium:
      return models::NavAgentOptions::medium(kind, featureDim);
    case Profile::kPaper:
      return models::NavAgentOptions::paper(kind, featureDim);
  }
  WINNAV_CHECK(false, "profile: unknown value ", static_cast<int>(profile));
  return {};
}

}  // namespace winnav::train
