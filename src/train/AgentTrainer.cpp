#include "winnav/train/AgentTrainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "AgentContext.h"
#include "AgentEval.h"
#include "Rollout.h"
#include "RunFolder.h"
#include "winnav/train/Threads.h"
#include "winnav/core/ProgressBar.h"
#include "winnav/core/Rng.h"
#include "winnav/core/Timer.h"

namespace winnav::train {
namespace fs = std::filesystem;

namespace {

const char* const kSelectionRule = "best val_unseen SPL over validations (ties: the earlier)";

// Iteration i takes the next batchSize instructions of a per-epoch seeded permutation.
std::vector<size_t> batchFor(int32_t iteration, const AgentTrainConfig& config, size_t numTrain) {
  std::vector<size_t> out;
  const size_t first = static_cast<size_t>(iteration - 1) * static_cast<size_t>(config.batchSize);
  for (size_t k = first; k < first + static_cast<size_t>(config.batchSize); ++k) {
    const size_t epoch = k / numTrain;
    std::vector<size_t> order(numTrain);
    std::iota(order.begin(), order.end(), 0);
    Rng rng = Rng::forItem(config.seed * 7 + 3, epoch);
    std::shuffle(order.begin(), order.end(), rng.engine());
    out.push_back(order[k % numTrain]);
  }
  return out;
}

// Where a run starts: iteration 1, or after the checkpoint of a resumed run.
struct StartPoint {
  AgentTrainConfig config;
  int32_t firstIteration = 1, bestIteration = 0;
  double bestSpl = -1;
};

StartPoint startPoint(const detail::RunFolder& run, const AgentTrainConfig& requested, bool resume) {
  StartPoint s{requested};
  if (!resume) return s;
  detail::AgentRunConfig storedRun = detail::readAgentRunConfig(run.dir());
  const AgentTrainConfig& stored = storedRun.config;
  s.config = stored;
  s.config.iterations = std::max(stored.iterations, requested.iterations);
  const io::Json last = run.readLast();
  const io::JsonWhere where(run.file("last.json").string());
  s.firstIteration = static_cast<int32_t>(io::asInt(io::requireField(last, "iteration", where), where.field("iteration"))) + 1;
  s.bestSpl = io::asFiniteNumber(io::requireField(last, "best_spl", where), where.field("best_spl"));
  s.bestIteration =
      static_cast<int32_t>(io::asInt(io::requireField(last, "best_iteration", where), where.field("best_iteration")));
  if (s.config.iterations > stored.iterations) {  // an extended run: its record says how long it now trains
    storedRun.json["train"]["iterations"] = s.config.iterations;
    run.rewriteConfig(storedRun.json);
  }
  return s;
}

}  // namespace

AgentTrainReport trainAgent(const fs::path& root, const fs::path& runDir, const AgentTrainConfig& requested,
                            bool resume, const AgentProgressFn& progress) {
  const Timer total;
  const detail::RunFolder run(runDir);
  StartPoint start = startPoint(run, requested, resume);
  const AgentTrainConfig& config = start.config;
  setTorchThreads(config.threads);
  const detail::AgentContext c = detail::loadAgentContext(root, config, progress);
  const detail::AgentSplit train = detail::loadAgentSplit(c, "train", config.maxTrainEpisodes);
  const detail::AgentSplit valSeen = detail::loadAgentSplit(c, "val_seen", config.maxEvalEpisodes);
  const detail::AgentSplit valUnseen = detail::loadAgentSplit(c, "val_unseen", config.maxEvalEpisodes);

  fs::create_directories(runDir);
  torch::manual_seed(config.seed);  // initial weights (a resume overwrites them)
  models::NavAgent net(detail::agentOptions(c));
  if (!config.textWeights.empty()) net->textEncoder()->loadNamedWeights(config.textWeights);
  net->to(c.device);
  torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(config.lr).weight_decay(config.weightDecay));
  if (resume) {
    run.loadLast(net, optimizer);
  } else {
    run.start(io::Json{{"train", config.toJson()},
                       {"data", fs::absolute(root).string()},
                       {"feature_dim", c.store->dim()},
                       {"selection", kSelectionRule}});
  }
  int64_t params = 0;
  for (const auto& p : net->parameters()) params += p.numel();
  const bool sampled = config.rlWeight > 0 || config.ilWeight == 0;
  if (progress) {
    const std::string kind = models::agentKindName(config.agent);
    progress("agent " + kind + (models::usesLocality(config.agent) ? std::string(" (map ") + enumName(config.map) + ")" : "") +
             ", profile " + enumName(config.profile) + ": " + std::to_string(params) + " parameters; " +
             std::to_string(train.task.episodes.size()) + " train / " + std::to_string(valSeen.task.episodes.size()) +
             " val_seen / " + std::to_string(valUnseen.task.episodes.size()) + " val_unseen instructions");
  }
  double lossSum = 0, successSum = 0;
  int32_t window = 0;
  Timer windowTime;
  for (int32_t it = start.firstIteration; it <= config.iterations; ++it) {
    torch::manual_seed(config.seed * 1000003ull + static_cast<uint64_t>(it));
    const std::vector<size_t> batch = batchFor(it, config, train.task.episodes.size());
    net->train();
    const double lrNow = config.warmup > 0 ? config.lr * std::min(1.0, static_cast<double>(it) / config.warmup) : config.lr;
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lrNow);
    optimizer.zero_grad();
    double loss = 0, success = 0;
    if (config.ilWeight > 0) {
      detail::Rollout r(c, net, train, batch, detail::RolloutMode::kTeacher,
                        Rng::forItem(config.seed + 1, static_cast<uint64_t>(it)).engine()());
      detail::RolloutResult res = r.run();
      res.loss.backward();
      loss += res.loss.item<double>();
    }
    if (sampled) {
      detail::Rollout r(c, net, train, batch, detail::RolloutMode::kSample,
                        Rng::forItem(config.seed + 2, static_cast<uint64_t>(it)).engine()());
      detail::RolloutResult res = r.run();
      res.loss.backward();
      loss += res.loss.item<double>();
      success = res.success;
    }
    torch::nn::utils::clip_grad_norm_(net->parameters(), config.gradClip);
    optimizer.step();
    lossSum += loss;
    successSum += success;
    ++window;
    const int32_t tick = std::max(1, config.validateEvery / 5);
    if (progress && (it % tick == 0 || it == config.iterations)) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s iter %d/%d  loss %.3f  train SR %s  %.2f it/s",
                    progressBar(static_cast<double>(it) / config.iterations).c_str(), it, config.iterations,
                    lossSum / window,
                    sampled ? (std::to_string(static_cast<int>(100 * successSum / window)) + "%").c_str()
                            : "(teacher forcing only)",
                    window / std::max(1e-9, windowTime.seconds()));
      progress(buf);
    }
    if (it % config.validateEvery == 0 || it == config.iterations) {
      const AgentScores seen = detail::scoreSplit(c, net, valSeen);
      const AgentScores unseen = detail::scoreSplit(c, net, valUnseen);
      const double spl = unseen.get("spl");
      const bool better = spl > start.bestSpl;
      if (better) {
        start.bestSpl = spl;
        start.bestIteration = it;
        run.saveBest(net);
      }
      run.appendLog(io::Json{{"iteration", it},
                             {"loss", lossSum / std::max(1, window)},
                             {"train_sr", 100 * successSum / std::max(1, window)},
                             {"val_seen", seen.toJson()},
                             {"val_unseen", unseen.toJson()},
                             {"best", better},
                             {"seconds", total.seconds()}});
      run.saveLast(net, optimizer,
                   io::Json{{"iteration", it},
                            {"best_spl", start.bestSpl},
                            {"best_iteration", start.bestIteration},
                            {"rng", {{"seed", config.seed}, {"next_iteration", it + 1}}}});
      if (progress) {
        progress("  validation @" + std::to_string(it) + ": " + detail::formatScores(seen) + " | " +
                 detail::formatScores(unseen) + (better ? "  (best)" : ""));
      }
      lossSum = successSum = 0;
      window = 0;
      windowTime.restart();
    }
  }
  AgentTrainReport report;
  report.config = config;
  report.bestIteration = start.bestIteration;
  models::NavAgent best = detail::loadAgentModel(c, run.file("best.pt"));
  report.valSeen = detail::scoreSplit(c, best, valSeen);
  report.valUnseen = detail::scoreSplit(c, best, valUnseen);
  report.seconds = total.seconds();
  detail::atomicWriteText(run.file("report.json"), io::Json{{"best_iteration", report.bestIteration},
                                                            {"val_seen", report.valSeen.toJson()},
                                                            {"val_unseen", report.valUnseen.toJson()},
                                                            {"seconds", report.seconds}}
                                                           .dump(1) +
                                                       "\n");
  return report;
}

}  // namespace winnav::train
