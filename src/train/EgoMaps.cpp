#include "EgoMaps.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "winnav/core/ViewGrid.h"

namespace winnav::train::detail {

EgoMaps::EgoMaps(const AgentContext& c, int32_t batch, uint64_t seed)
    : c_(c),
      rng_(seed),
      moveCos_(static_cast<size_t>(batch), 0.0f),
      moveSin_(static_cast<size_t>(batch), 0.0f),
      moveStart_(static_cast<size_t>(batch), 1.0f) {
  if (c_.config.map == MapSource::kPredicted) {
    state_ = c_.predictor->net->initialState(batch, torch::TensorOptions().device(c_.device));
  }
}

void EgoMaps::moved(int32_t b, double relMoveRad) {
  moveCos_[b] = static_cast<float>(std::cos(relMoveRad));
  moveSin_[b] = static_cast<float>(std::sin(relMoveRad));
  moveStart_[b] = 0;
}

torch::Tensor EgoMaps::next(const sim::BatchObservation& obs, const std::vector<ItemFrame>& frames) {
  const int32_t b = obs.batchSize;
  const int32_t cells = c_.mapConfig.grid * c_.mapConfig.grid;
  if (c_.config.map == MapSource::kPredicted) {
    // The predictor reads the 12 horizon views.
    const int64_t d = c_.store->dim();
    torch::Tensor f = torch::zeros({b, kHeadingCount, d});
    torch::Tensor depth = torch::zeros({b, kHeadingCount});
    torch::Tensor heading = torch::zeros({b});
    torch::Tensor action = torch::zeros({b, 3});
    for (int32_t i = 0; i < b; ++i) {
      const graph::NavGraph& g = *frames[i].graph;
      const std::string key = features::featureKey(g.scan(), g.viewpointId(obs.node[i]));
      const float* src = c_.store->features(key);
      std::copy_n(src + kHorizonFirstView * d, kHeadingCount * d, f[i].data_ptr<float>());
      if (const float* dep = c_.store->depthM(key)) {
        std::copy_n(dep + kHorizonFirstView, kHeadingCount, depth[i].data_ptr<float>());
      }
      heading[i] = static_cast<float>(snapHeadingRad(obs.headingRad[i]));
      action[i][0] = moveCos_[i];
      action[i][1] = moveSin_[i];
      action[i][2] = moveStart_[i];
    }
    torch::NoGradGuard noGrad;
    const models::LocalityStep s = c_.predictor->net->step(f.to(c_.device), depth.to(c_.device), heading.to(c_.device),
                                                           action.to(c_.device), state_);
    return torch::softmax(s.logits, -1).to(torch::kCPU);
  }
  torch::Tensor maps = torch::zeros({b, cells, kMapClasses});
  auto a = maps.accessor<float, 3>();
  for (int32_t i = 0; i < b; ++i) {
    if (c_.config.map == MapSource::kRandom) {
      for (int32_t k = 0; k < cells; ++k) a[i][k][rng_.uniformInt(0, kMapClasses - 1)] = 1.0f;
      continue;
    }
    const graph::NavGraph& g = *frames[i].graph;
    const std::string key = features::featureKey(g.scan(), g.viewpointId(obs.node[i]));
    if (!c_.table->contains(key)) continue;
    const int8_t* m = c_.table->map(key, headingStep(obs.headingRad[i]));
    std::vector<int32_t> where(static_cast<size_t>(cells));
    std::iota(where.begin(), where.end(), 0);
    if (c_.config.map == MapSource::kRandomDirection) std::shuffle(where.begin(), where.end(), rng_.engine());
    for (int32_t k = 0; k < cells; ++k) {
      if (m[k] == knowledge::kCellUnknown) continue;
      a[i][where[k]][m[k] == knowledge::kCellNone ? kMapClasses - 1 : m[k]] = 1.0f;
    }
  }
  return maps;
}

}  // namespace winnav::train::detail
