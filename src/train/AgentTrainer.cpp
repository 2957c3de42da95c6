#include "winnav/train/AgentTrainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>

#include "AgentContext.h"
#include "AgentEval.h"
#include "GradientSync.h"
#include "Rollout.h"
#include "RunFolder.h"
#include "winnav/train/Threads.h"
#include "winnav/core/AtomicFile.h"
#include "winnav/core/PhaseClock.h"
#include "winnav/core/ProgressBar.h"
#include "winnav/core/Rng.h"
#include "winnav/core/Timer.h"

namespace winnav::train {
namespace fs = std::filesystem;

namespace {

std::string selectionRule(SelectSplit split) {
  return std::string("best ") + enumName(split) + " SPL over validations (ties: the earlier)";
}

// The RNG stream of (iteration, rank): rank 0's is the single process's.
uint64_t streamOf(int32_t iteration, const RankSpec& ranks) {
  return static_cast<uint64_t>(iteration) + (static_cast<uint64_t>(ranks.rank) << 32);
}

// How long ranks wait for each other to start, and in an iteration (rank 0 validates while the
// others wait).
constexpr std::chrono::minutes kJoinTimeout{5};
constexpr std::chrono::hours kStepTimeout{3};

// Where a run starts: iteration 1, or after the checkpoint of a resumed run.
struct StartPoint {
  AgentTrainConfig config;
  int32_t firstIteration = 1, bestIteration = 0;
  double bestSpl = -1;
};

StartPoint startPoint(const detail::RunFolder& run, const AgentTrainConfig& requested, bool resume, bool lead) {
  StartPoint s{requested};
  if (!resume) return s;
  detail::AgentRunConfig storedRun = detail::readAgentRunConfig(run.dir());
  const AgentTrainConfig& stored = storedRun.config;
  s.config = stored;
  s.config.iterations = std::max(stored.iterations, requested.iterations);
  const io::Json last = run.readLast();
  const io::JsonWhere where(run.file("last.json").string());
  // Checked before any narrowing: a checkpoint lies within the run it belongs to.
  const int64_t iteration = io::asInt(io::requireField(last, "iteration", where), where.field("iteration"));
  WINNAV_CHECK(iteration >= 1 && iteration <= stored.iterations, where.field("iteration").str(), ": ", iteration,
               " is not an iteration of this run (1..", stored.iterations, ", config.json)");
  const int64_t best = io::asInt(io::requireField(last, "best_iteration", where), where.field("best_iteration"));
  WINNAV_CHECK(best >= 0 && best <= iteration, where.field("best_iteration").str(), ": ", best,
               " is not an iteration up to the checkpoint's (0..", iteration, ")");
  s.firstIteration = static_cast<int32_t>(iteration) + 1;
  s.bestIteration = static_cast<int32_t>(best);
  s.bestSpl = io::asFiniteNumber(io::requireField(last, "best_spl", where), where.field("best_spl"));
  if (lead) run.rewindLog("iteration", iteration);  // lines a kill left after the checkpoint come again
  if (lead && s.config.iterations > stored.iterations) {  // an extended run: its record says how long it now trains
    storedRun.json["train"]["iterations"] = s.config.iterations;
    run.rewriteConfig(storedRun.json);
  }
  return s;
}

}  // namespace

AgentTrainReport trainAgent(const fs::path& root, const fs::path& runDir, const AgentTrainConfig& requested,
                            const TrainSession& session, const AgentProgressFn& progress) {
  const Timer total;
  WINNAV_CHECK(std::isfinite(session.maxMinutes) && session.maxMinutes >= 0,
               "train: --max-minutes must be >= 0, got ", session.maxMinutes);
  const RankSpec& ranks = session.ranks;
  const bool lead = ranks.rank == 0;  // validates, logs and writes the run folder
  const AgentProgressFn say = lead ? progress : AgentProgressFn{};
  const detail::RunFolder run(runDir);
  StartPoint start = startPoint(run, requested, session.resume, lead);
  const AgentTrainConfig& config = start.config;
  setTorchThreads(config.threads);
  const detail::AgentContext c = detail::loadAgentContext(root, config, say);
  const detail::AgentSplit train = detail::loadTrainSplit(c);
  const detail::AgentSplit valSeen = detail::loadAgentSplit(c, "val_seen", config.maxEvalEpisodes);
  const detail::AgentSplit valUnseen = detail::loadAgentSplit(c, "val_unseen", config.maxEvalEpisodes);
  std::unique_ptr<detail::GradientSync> sync;
  if (ranks.distributed()) sync = std::make_unique<detail::GradientSync>(ranks, kJoinTimeout, kStepTimeout);

  if (lead) fs::create_directories(runDir);
  torch::manual_seed(config.seed);  // initial weights, the same on every rank (a resume overwrites them)
  models::NavAgent net(detail::agentOptions(c));
  net->setShortcuts(session.shortcuts);
  if (!config.textWeights.empty()) net->textEncoder()->loadNamedWeights(config.textWeights);
  net->to(c.device);
  torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(config.lr).weight_decay(config.weightDecay));
  if (!config.init.empty() && !session.resume) detail::loadInitialModel(net, config.init);
  if (session.resume) {
    run.loadLast(net, optimizer);
  } else if (lead) {
    run.start(io::Json{{"train", config.toJson()},
                       {"data", fs::absolute(root).string()},
                       {"feature_dim", c.store->dim()},
                       {"selection", selectionRule(config.select)}});
  }
  const std::vector<torch::Tensor> parameters = net->parameters();
  int64_t params = 0;
  for (const auto& p : parameters) params += p.numel();
  const bool sampled = config.rlWeight > 0 || config.ilWeight == 0;
  if (say) {
    const std::string kind = models::agentKindName(config.agent);
    say("agent " + kind + (models::usesLocality(config.agent) ? std::string(" (map ") + enumName(config.map) + ")" : "") +
        (config.task == io::Task::kReverie ? ", REVERIE" : "") +
        ", profile " + enumName(config.profile) + ": " + std::to_string(params) + " parameters; " +
        std::to_string(train.firstAugmented) + " train " +
        (train.numAugmented() > 0 ? "+ " + std::to_string(train.numAugmented()) + " augmented (" +
                                        std::to_string(config.augmentedPerIteration(config.batchSize * ranks.worldSize)) +
                                        " per iteration) "
                                  : std::string()) +
        "/ " + std::to_string(valSeen.task.episodes.size()) +
        " val_seen / " + std::to_string(valUnseen.task.episodes.size()) + " val_unseen instructions" +
        (ranks.distributed() ? "; " + std::to_string(ranks.worldSize) + " ranks of " +
                                   std::to_string(config.batchSize) + " instructions each"
                             : ""));
  }
  AgentTrainReport report;
  report.config = config;
  report.lastIteration = start.firstIteration - 1;
  auto checkpoint = [&](int32_t it) {
    run.saveLast(net, optimizer,
                 io::Json{{"iteration", it},
                          {"best_spl", start.bestSpl},
                          {"best_iteration", start.bestIteration},
                          {"rng", {{"seed", config.seed}, {"next_iteration", it + 1}}}},
                 it);
  };
  const double episodesPerIteration = static_cast<double>(config.batchSize) * ranks.worldSize;
  double lossSum = 0, successSum = 0, agreementSum = 0;
  int32_t window = 0;
  Timer windowTime;
  if (session.profile) phases::take();  // a clean table
  for (int32_t it = start.firstIteration; it <= config.iterations; ++it) {
    const Timer iterationTime;
    phases::enable(session.profile);
    torch::manual_seed(config.seed * 1000003ull + streamOf(it, ranks));
    const std::vector<size_t> batch = detail::iterationBatch(it, config, train, ranks);
    net->train();
    const double lrNow = config.learningRate(it);
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lrNow);
    {
      const phases::PhaseScope phase("optimizer (zero, clip, AdamW)");
      optimizer.zero_grad();
    }
    // This rank's loss terms and the sampled pass's success (averaged over ranks below).
    enum Term : size_t { kLoss, kIl, kRl, kTarget, kHistory, kGrounding, kSuccess, kAgreement, kNumTerms };
    std::vector<double> terms(kNumTerms, 0.0);
    if (config.ilWeight > 0) {
      detail::Rollout r(c, net, train, batch, detail::RolloutMode::kTeacher,
                        Rng::forItem(config.seed + 1, streamOf(it, ranks)).engine()());
      detail::RolloutResult res = r.run();
      {
        const phases::PhaseScope phase("backward");
        res.loss.backward();
      }
      terms[kLoss] += res.loss.item<double>();
      terms[kIl] += res.ilLoss;
      terms[kTarget] += res.targetLoss;
      terms[kGrounding] += res.groundingLoss;
      terms[kAgreement] = res.teacherAgreement;
    }
    if (sampled) {
      detail::Rollout r(c, net, train, batch, detail::RolloutMode::kSample,
                        Rng::forItem(config.seed + 2, streamOf(it, ranks)).engine()());
      detail::RolloutResult res = r.run();
      {
        const phases::PhaseScope phase("backward");
        res.loss.backward();
      }
      terms[kLoss] += res.loss.item<double>();
      terms[kRl] += res.rlLoss;
      terms[kTarget] += res.targetLoss;
      terms[kHistory] += res.historyLoss;
      terms[kGrounding] += res.groundingLoss;
      terms[kSuccess] = res.success;
    }
    // Rank 0 decides when time is up; the decision travels with the gradients.
    bool stop = lead && session.maxMinutes > 0 && it < config.iterations && total.seconds() >= 60 * session.maxMinutes;
    if (sync) {
      std::vector<double> shared = terms;
      shared.push_back(stop ? 1.0 : 0.0);
      {
        const phases::PhaseScope phase("gradient all-reduce");
        shared = sync->averageGradients(parameters, shared);
      }
      for (size_t k = 0; k < kNumTerms; ++k) terms[k] = shared[k] / ranks.worldSize;
      stop = shared.back() > 0;
    }
    {
      const phases::PhaseScope phase("optimizer (zero, clip, AdamW)");
      torch::nn::utils::clip_grad_norm_(parameters, config.gradClip);
      optimizer.step();
    }
    phases::enable(false);
    report.iterationSeconds += iterationTime.seconds();
    ++report.iterationsRun;
    report.lastIteration = it;
    lossSum += terms[kLoss];
    successSum += terms[kSuccess];
    agreementSum += terms[kAgreement];
    ++window;
    if (lead) {
      io::Json scalars{{"loss", terms[kLoss]},
                       {"il", terms[kIl]},
                       {"target", terms[kTarget]},
                       {"episodes_per_s", episodesPerIteration / std::max(1e-9, iterationTime.seconds())},
                       {"lr", lrNow}};
      if (sampled) {
        scalars["rl"] = terms[kRl];
        scalars["history"] = terms[kHistory];
        scalars["train_sr"] = 100 * terms[kSuccess];
      }
      if (config.ilWeight > 0) scalars["teacher_agreement"] = 100 * terms[kAgreement];
      if (config.task == io::Task::kReverie) scalars["grounding"] = terms[kGrounding];
      run.appendLog(io::Json{{"iteration", it}, {"train", scalars}});
    }
    const int32_t tick = std::max(1, config.validateEvery / 5);
    if (say && (it % tick == 0 || it == config.iterations)) {
      // Under teacher forcing every episode follows the reference, so its SR says nothing; the
      // figure there is how often the agent's own choice was the teacher's.
      std::string trainText;
      if (sampled) trainText = "train SR " + std::to_string(static_cast<int>(std::lround(100 * successSum / window))) + "%";
      if (config.ilWeight > 0) {
        trainText += std::string(trainText.empty() ? "" : ", ") + "teacher's action chosen " +
                 std::to_string(static_cast<int>(std::lround(100 * agreementSum / window))) + "%";
      }
      const int32_t doneHere = it - start.firstIteration + 1;
      char buf[240];
      std::snprintf(buf, sizeof buf, "%s iter %d/%d  loss %.3f  %s  %.2f it/s  %s",
                    progressBar(static_cast<double>(it) / config.iterations).c_str(), it, config.iterations,
                    lossSum / window, trainText.c_str(), window / std::max(1e-9, windowTime.seconds()),
                    etaText(total.seconds(), doneHere, config.iterations - it).c_str());
      say(buf);
    }
    const bool validate = it % config.validateEvery == 0 || it == config.iterations;
    if (validate && lead) {
      const AgentScores seen = detail::scoreSplit(c, net, valSeen);
      const AgentScores unseen = detail::scoreSplit(c, net, valUnseen);
      const double spl = (config.select == SelectSplit::kValSeen ? seen : unseen).get("spl");
      const bool better = spl > start.bestSpl;
      if (better) {
        start.bestSpl = spl;
        start.bestIteration = it;
        run.saveBest(net);
      }
      io::Json line{{"iteration", it},
                    {"loss", lossSum / std::max(1, window)},
                    {"val_seen", seen.toJson()},
                    {"val_unseen", unseen.toJson()},
                    {"best", better},
                    {"seconds", total.seconds()}};
      if (sampled) line["train_sr"] = 100 * successSum / std::max(1, window);
      if (config.ilWeight > 0) line["teacher_agreement"] = 100 * agreementSum / std::max(1, window);
      run.appendLog(line);
      checkpoint(it);
      if (say) {
        say("  validation @" + std::to_string(it) + ": " + detail::formatScores(seen) + " | " +
            detail::formatScores(unseen) + (better ? "  (best)" : ""));
      }
    }
    if (validate) {
      lossSum = successSum = agreementSum = 0;
      window = 0;
      windowTime.restart();
    }
    if (stop) {
      if (lead && !validate) checkpoint(it);
      report.finished = false;
      break;
    }
  }
  report.bestIteration = start.bestIteration;
  report.seconds = total.seconds();
  if (session.profile) report.phases = phases::take();
  if (lead) {
    run.appendSession(io::Json{{"first_iteration", start.firstIteration},
                               {"last_iteration", report.lastIteration},
                               {"seconds", report.seconds},
                               {"processes", ranks.worldSize},
                               {"threads", config.threads},
                               {"stopped_early", !report.finished}});
  }
  if (!report.finished) {
    if (say) {
      say("stopped at iteration " + std::to_string(report.lastIteration) + " of " + std::to_string(config.iterations) +
          " after " + std::to_string(static_cast<int>(report.seconds / 60)) + " min (--max-minutes); continue with --resume");
    }
    return report;
  }
  if (!lead) return report;
  models::NavAgent best = detail::loadAgentModel(c, run.file("best.pt"));
  report.valSeen = detail::scoreSplit(c, best, valSeen);
  report.valUnseen = detail::scoreSplit(c, best, valUnseen);
  report.seconds = total.seconds();
  const io::Json reportJson{{"best_iteration", report.bestIteration},
                            {"val_seen", report.valSeen.toJson()},
                            {"val_unseen", report.valUnseen.toJson()},
                            {"seconds", report.seconds}};
  writeFileAtomically(run.file("report.json"), reportJson.dump(1) + "\n");
  return report;
}

}  // namespace winnav::train
