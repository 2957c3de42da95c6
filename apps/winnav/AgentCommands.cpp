// `winnav train` and `winnav bench agent`: the navigation agents' training and their speed.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "Commands.h"
#include "ConfigFlags.h"
#include "winnav/bench/ModelBenchmarks.h"
#include "winnav/core/Error.h"
#include "winnav/experiments/BenchTables.h"
#include "winnav/experiments/ResultsTable.h"
#include "winnav/models/AgentKind.h"
#include "winnav/train/AgentTrainer.h"

namespace winnav::cli {
namespace {

struct TrainOptions {
  std::string data, features, out;
  bool resume = false;
  train::AgentTrainConfig config;  ///< every other flag (ConfigFlags.h)
  bool iterationsGiven = false;
};

struct BenchAgentOptions {
  std::string profile = "small";
  int64_t dim = 74;
  int32_t threads = 2;
};

/// IL + A2C training of a navigation agent into a run folder.
void trainAgent(const TrainOptions& o) {
  train::AgentTrainConfig c = o.config;
  c.features = resolveFeatures(o.data, o.features);
  WINNAV_CHECK(o.resume || !c.features.empty(), "--features is required (a file or a NAME in ROOT/features/)");
  if (o.resume && !o.iterationsGiven) c.iterations = 1;  // keep the run's own count
  const train::AgentTrainReport r = train::trainAgent(o.data, o.out, c, o.resume, logLine);
  std::printf("best model: %s/best.pt (iteration %d, %.0f s)\n", o.out.c_str(), r.bestIteration, r.seconds);
  const bool otherMap = models::usesLocality(r.config.agent) && r.config.map != train::MapSource::kPredicted;
  experiments::ResultRow row{
      std::string(models::agentKindName(r.config.agent)) + (otherMap ? std::string(" (") + enumName(r.config.map) + " map)" : ""),
      {}};
  row.add(r.valSeen);
  row.add(r.valUnseen);
  std::cout << experiments::resultsTable({row}, {"val_seen", "val_unseen"}).text();
}

void benchAgent(const BenchAgentOptions& o) {
  const auto rows = bench::benchAgents(parseEnum<train::Profile>(o.profile, "bench agent", "profile"), o.dim, o.threads);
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
  // Every field of the run's config, with its default and range (train/AgentTrainConfig.h).
  addConfigFlags(trainCmd, tr->config);
  trainCmd->add_option("--out", tr->out, "run folder")->required();
  trainCmd->add_flag("--resume", tr->resume, "continue the run in --out from its last checkpoint");
  trainCmd->callback([tr, trainCmd] {
    tr->iterationsGiven = trainCmd->count("--iterations") > 0;
    trainAgent(*tr);
  });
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
