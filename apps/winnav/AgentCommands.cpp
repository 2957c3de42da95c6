// `winnav train` and `winnav bench agent`: the navigation agents' training and their speed.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "Commands.h"
#include "winnav/core/Error.h"
#include "winnav/experiments/BenchTables.h"
#include "winnav/experiments/ResultsTable.h"
#include "winnav/models/NavAgent.h"
#include "winnav/train/AgentTrainer.h"

namespace winnav::cli {
namespace {

struct TrainOptions {
  std::string data, features, agent = "tdstp", map = "predicted", profile = "small", device = "cpu", out,
      locality, vocab, textWeights;
  int32_t iterations = 0, validateEvery = 0, batchSize = 0, maxTrainEpisodes = 0, maxEvalEpisodes = 0, warmup = -1;
  double ilWeight = -1, rlWeight = -1, historyTeacherWeight = -1, lr = 0, featureDropout = -1;  ///< < 0 / 0: the trainer's default
  uint64_t seed = 0;
  bool resume = false;
};

struct BenchAgentOptions {
  std::string profile = "small";
  int64_t dim = 74;
  int32_t threads = 2;
};

/// IL + A2C training of a navigation agent into a run folder.
void trainAgent(const TrainOptions& o) {
  train::AgentTrainConfig c;
  c.agent = o.agent;
  c.map = o.map;
  c.profile = o.profile;
  c.device = o.device;
  c.features = resolveFeatures(o.data, o.features);
  WINNAV_CHECK(o.resume || !c.features.empty(), "--features is required (a file or a NAME in ROOT/features/)");
  c.locality = o.locality;
  c.vocab = o.vocab;
  c.textWeights = o.textWeights;
  if (o.iterations > 0) c.iterations = o.iterations;
  if (o.resume && o.iterations == 0) c.iterations = 1;  // keep the run's own count
  if (o.validateEvery > 0) c.validateEvery = o.validateEvery;
  if (o.batchSize > 0) c.batchSize = o.batchSize;
  if (o.ilWeight >= 0) c.ilWeight = o.ilWeight;
  if (o.rlWeight >= 0) c.rlWeight = o.rlWeight;
  if (o.historyTeacherWeight >= 0) c.historyTeacherWeight = o.historyTeacherWeight;
  if (o.lr > 0) c.lr = o.lr;
  if (o.warmup >= 0) c.warmup = o.warmup;
  if (o.featureDropout >= 0) c.featureDropout = o.featureDropout;
  c.maxTrainEpisodes = o.maxTrainEpisodes;
  c.maxEvalEpisodes = o.maxEvalEpisodes;
  c.seed = o.seed;
  const train::AgentTrainReport r = train::trainAgent(o.data, o.out, c, o.resume, logLine);
  std::printf("best model: %s/best.pt (iteration %d, %.0f s)\n", o.out.c_str(), r.bestIteration, r.seconds);
  const bool otherMap = models::usesLocality(models::parseAgentKind(r.config.agent)) && r.config.map != "predicted";
  experiments::ResultRow row{r.config.agent + (otherMap ? " (" + r.config.map + " map)" : ""), {}};
  row.add(r.valSeen);
  row.add(r.valUnseen);
  std::cout << experiments::resultsTable({row}, {"val_seen", "val_unseen"}).text();
}

void benchAgent(const BenchAgentOptions& o) {
  const auto rows = train::benchAgents(o.profile, o.dim, o.threads);
  std::printf("agents, %s profile, %d threads, synthetic R2R-sized inputs (D=%lld)\n", o.profile.c_str(), o.threads,
              static_cast<long long>(o.dim));
  std::cout << experiments::agentBenchTable(rows).text();
}

}  // namespace

void registerAgentCommands(CLI::App& app) {
  auto tr = std::make_shared<TrainOptions>();
  auto* trainCmd = app.add_subcommand("train", "Train a navigation agent (IL + A2C) into a run folder");
  trainCmd->add_option("--data", tr->data, "dataset root")->required();
  trainCmd->add_option("--features", tr->features, "feature file, or NAME for ROOT/features/NAME.hdf5");
  trainCmd->add_option("--agent", tr->agent, "vlnbert | win-vlnbert | tdstp | win-stp")
      ->check(CLI::IsMember({"vlnbert", "win-vlnbert", "tdstp", "win-stp"}));
  trainCmd->add_option("--map", tr->map, "WIN map source: predicted | gt | random | random-dir")
      ->check(CLI::IsMember({"predicted", "gt", "random", "random-dir"}));
  trainCmd->add_option("--locality", tr->locality, "Locality Predictor run folder (WIN agents)");
  trainCmd->add_option("--profile", tr->profile, "small | paper")->check(CLI::IsMember({"small", "paper"}));
  trainCmd->add_option("--device", tr->device, "cpu | cuda")->check(CLI::IsMember({"cpu", "cuda"}));
  trainCmd->add_option("--iterations", tr->iterations, "training iterations")->check(CLI::PositiveNumber);
  trainCmd->add_option("--validate-every", tr->validateEvery, "iterations between validations")->check(CLI::PositiveNumber);
  trainCmd->add_option("--batch", tr->batchSize, "instructions per iteration")->check(CLI::PositiveNumber);
  trainCmd->add_option("--il-weight", tr->ilWeight, "lambda_IL")->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--rl-weight", tr->rlWeight, "weight of the A2C pass (0: imitation only)")->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--teacher-weight", tr->historyTeacherWeight,
                       "history-teacher loss on sampled rollouts (with --il-weight 0: student forcing)")
      ->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--lr", tr->lr, "AdamW learning rate")->check(CLI::PositiveNumber);
  trainCmd->add_option("--warmup", tr->warmup, "iterations of linear learning-rate warm-up")->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--feature-dropout", tr->featureDropout, "dropout on the view features")->check(CLI::Range(0.0, 0.95));
  trainCmd
      ->add_option("--max-train", tr->maxTrainEpisodes,
                   "use the first train paths up to N instructions (whole paths: a few more)")
      ->check(CLI::NonNegativeNumber);
  trainCmd
      ->add_option("--max-eval", tr->maxEvalEpisodes,
                   "validate on the first paths up to N instructions (whole paths)")
      ->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--vocab", tr->vocab, "WordPiece vocabulary (default: bert-base-uncased)");
  trainCmd->add_option("--text-weights", tr->textWeights, "converted BERT weights for the text encoder");
  trainCmd->add_option("--seed", tr->seed, "random seed")->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--out", tr->out, "run folder")->required();
  trainCmd->add_flag("--resume", tr->resume, "continue the run in --out from its last checkpoint");
  trainCmd->callback([tr] { trainAgent(*tr); });
}

void registerAgentBench(CLI::App& bench) {
  auto o = std::make_shared<BenchAgentOptions>();
  auto* cmd = bench.add_subcommand("agent", "Agent step latency (batch 1) and training episodes/s (batch 8)");
  cmd->add_option("--profile", o->profile, "small | paper")->check(CLI::IsMember({"small", "paper"}));
  cmd->add_option("--dim", o->dim, "feature size D")->check(CLI::Range(1, 4096));
  cmd->add_option("--threads", o->threads, "threads")->check(CLI::Range(1, 256));
  cmd->callback([o] { benchAgent(*o); });
}

}  // namespace winnav::cli
