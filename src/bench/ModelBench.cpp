#include <torch/torch.h>

#include "winnav/bench/ModelBenchmarks.h"
#include "winnav/core/Timer.h"
#include "winnav/core/ViewGrid.h"
#include "winnav/models/LocalityPredictor.h"
#include "winnav/models/NavAgent.h"
#include "winnav/train/AgentProfile.h"
#include "winnav/train/LocalityTrainer.h"
#include "winnav/train/Threads.h"

namespace winnav::bench {

std::vector<AgentBenchRow> benchAgents(train::Profile profile, int64_t featureDim, int32_t threads, bool shortcuts) {
  train::setTorchThreads(threads);
  constexpr int64_t kTokens = 60, kCands = 5, kSteps = 6;
  std::vector<AgentBenchRow> rows;
  // R2R's four agents, then the STP agents' REVERIE step: kObjects object tokens per
  // viewpoint (REVERIE's 99th percentile is 20, its mean 3.7) and the grounding loss.
  constexpr int64_t kObjects = 8;
  using models::AgentKind;
  const std::vector<std::pair<AgentKind, bool>> agents = {{AgentKind::kVlnBert, false}, {AgentKind::kWinVlnBert, false},
                                                          {AgentKind::kTdStp, false},   {AgentKind::kWinStp, false},
                                                          {AgentKind::kTdStp, true},    {AgentKind::kWinStp, true}};
  for (const auto& [kind, objects] : agents) {
    torch::manual_seed(0);
    models::NavAgentOptions o = train::profileOptions(profile, kind, featureDim);
    o.objects = objects;
    models::NavAgent net(o);
    net->setShortcuts(shortcuts);
    AgentBenchRow row;
    row.agent = std::string(models::agentKindName(kind)) + (objects ? " (REVERIE, 8 objects)" : "");
    for (const auto& p : net->parameters()) row.parameters += p.numel();
    auto episode = [&](int64_t b, bool grad) {
      const torch::Tensor ids = torch::randint(1000, 2000, {b, kTokens}, torch::kInt64);
      models::NavState s = net->start(ids, torch::ones({b, kTokens}, torch::kBool));
      torch::Tensor loss = torch::zeros({});
      for (int64_t t = 0; t < kSteps; ++t) {
        const models::NavStepOutput out = net->step(models::randomStepInput(o, b, t, kCands, kObjects), s);
        if (grad) loss = loss + torch::nn::functional::cross_entropy(out.logits, torch::zeros({b}, torch::kInt64));
        if (grad && objects) {
          loss = loss + torch::nn::functional::cross_entropy(out.objectLogits, torch::zeros({b}, torch::kInt64));
        }
      }
      return loss;
    };
    {
      torch::NoGradGuard noGrad;
      net->eval();
      episode(1, false);  // warm-up
      const Timer t0;
      constexpr int kEpisodes = 5;
      for (int k = 0; k < kEpisodes; ++k) episode(1, false);
      row.stepMs = 1000.0 * t0.seconds() / (kEpisodes * kSteps);
    }
    net->train();
    torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(1e-4));
    auto trainStep = [&] {
      opt.zero_grad();
      episode(8, true).backward();
      opt.step();
    };
    trainStep();
    const Timer t0;
    constexpr int kBatches = 3;
    for (int k = 0; k < kBatches; ++k) trainStep();
    row.trainEpisodesPerS = 8.0 * kBatches / t0.seconds();
    rows.push_back(row);
  }
  return rows;
}


LocalityBench benchLocalityPredictor(int32_t grid, int64_t featureDim, int32_t threads) {
  train::setTorchThreads(threads);
  torch::manual_seed(0);
  train::LocalityTrainConfig c;
  c.grid = grid;
  models::LocalityPredictor net(localityPredictorOptions(c, featureDim));
  net->eval();
  torch::NoGradGuard noGrad;
  LocalityBench out;
  for (const auto& p : net->parameters()) out.parameters += p.numel();
  auto run = [&](int64_t b, int32_t steps) {
    const torch::Tensor f = torch::rand({b, kHeadingCount, featureDim});
    const torch::Tensor d = torch::rand({b, kHeadingCount}) * 4;
    const torch::Tensor h = torch::rand({b}) * 6.28;
    const torch::Tensor a = torch::zeros({b, 3});
    models::LocalityState state = net->initialState(b);
    for (int32_t i = 0; i < 5; ++i) net->step(f, d, h, a, state);  // warm-up
    const Timer t0;
    for (int32_t i = 0; i < steps; ++i) net->step(f, d, h, a, state);
    return t0.seconds() / steps;
  };
  const double one = run(1, 300);
  const double many = run(32, 100);
  out.batch1Ms = 1000.0 * one;
  out.batch1StepsPerS = 1.0 / one;
  out.batch32StepsPerS = 32.0 / many;
  return out;
}


}  // namespace winnav::bench
