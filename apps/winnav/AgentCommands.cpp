// `winnav train` and `winnav bench agent`: the navigation agents' training and their speed.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "Commands.h"
#include "ConfigFlags.h"
#include "winnav/bench/ModelBenchmarks.h"
#include "winnav/core/Error.h"
#include "winnav/experiments/BenchTables.h"
#include "winnav/experiments/ResultsTable.h"
#include "winnav/models/AgentKind.h"
#include "winnav/train/AgentTrainer.h"
#include "winnav/train/Distributed.h"

namespace winnav::cli {
namespace {

struct TrainOptions {
  std::string data, features, out;
  bool resume = false;
  double maxMinutes = 0;
  int32_t nproc = 1;
  train::AgentTrainConfig config;  ///< every other flag (ConfigFlags.h)
  bool iterationsGiven = false;
};

/// This process's arguments after the executable (/proc/self/cmdline), for the ranks that
/// `--nproc` starts as children.
std::vector<std::string> ownArguments() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> args;
  for (std::string a; std::getline(in, a, '\0');) args.push_back(a);
  WINNAV_CHECK(!args.empty(), "--nproc: cannot read this process's arguments (/proc/self/cmdline)");
  args.erase(args.begin());
  return args;
}

/// This process's place among data-parallel ranks: the environment's (torchrun, or a parent
/// that ran --nproc), else rank 0 of `nproc` with ranks 1.. started into `children`, logging to
/// `logDir`.
train::RankSpec joinRanks(int32_t nproc, const std::filesystem::path& logDir, std::optional<train::LocalRanks>& children) {
  const train::RankSpec fromEnvironment = train::rankFromEnvironment();
  if (fromEnvironment.distributed() || nproc <= 1) return fromEnvironment;
  children.emplace("/proc/self/exe", ownArguments(), nproc, logDir);
  return children->spec();
}

struct BenchTrainOptions {
  std::string data, features;
  int32_t nproc = 1;
  bool noShortcuts = false;
  train::AgentTrainConfig config;
};

struct BenchAgentOptions {
  std::string profile = "small";
  int64_t dim = 74;
  int32_t threads = 2;
  bool noShortcuts = false;
};

/// IL + A2C training of a navigation agent into a run folder.
void trainAgent(const TrainOptions& o) {
  train::AgentTrainConfig c = o.config;
  c.features = resolveFeatures(o.data, o.features);
  WINNAV_CHECK(o.resume || !c.features.empty(), "--features is required (a file or a NAME in ROOT/features/)");
  if (o.resume && !o.iterationsGiven) c.iterations = 1;  // keep the run's own count
  train::TrainSession session;
  session.resume = o.resume;
  session.maxMinutes = o.maxMinutes;
  std::optional<train::LocalRanks> children;
  session.ranks = joinRanks(o.nproc, o.out, children);
  const train::AgentTrainReport r = train::trainAgent(o.data, o.out, c, session, logLine);
  if (children) children->wait();
  if (session.ranks.rank > 0) return;  // rank 0 reports
  if (!r.finished) {
    const std::string ranks = session.ranks.distributed() ? " --nproc " + std::to_string(session.ranks.worldSize) : "";
    std::printf("stopped at iteration %d of %d (%.0f s); continue with: winnav train --data %s --out %s --resume%s\n",
                r.lastIteration, r.config.iterations, r.seconds, o.data.c_str(), o.out.c_str(), ranks.c_str());
    return;
  }
  std::printf("best model: %s/best.pt (iteration %d, %.0f s)\n", o.out.c_str(), r.bestIteration, r.seconds);
  const bool otherMap = models::usesLocality(r.config.agent) && r.config.map != train::MapSource::kPredicted;
  experiments::ResultRow row{
      std::string(models::agentKindName(r.config.agent)) + (otherMap ? std::string(" (") + enumName(r.config.map) + " map)" : ""),
      {}};
  row.add(r.valSeen);
  row.add(r.valUnseen);
  std::cout << experiments::resultsTable({row}, {"val_seen", "val_unseen"}, r.config.task).text();
}

/// Real training iterations on a dataset root, timed by phase (core/PhaseClock.h).
void benchTrain(const BenchTrainOptions& o, bool iterationsGiven) {
  train::AgentTrainConfig c = o.config;
  c.features = resolveFeatures(o.data, o.features);
  WINNAV_CHECK(!c.features.empty(), "--features is required (a file or a NAME in ROOT/features/)");
  if (!iterationsGiven) c.iterations = 20;
  c.validateEvery = c.iterations;                  // one validation, at the end, not timed
  if (c.maxEvalEpisodes == 0) c.maxEvalEpisodes = 8;
  train::TrainSession session;
  session.profile = true;
  session.shortcuts = !o.noShortcuts;
  const std::filesystem::path run =
      std::filesystem::temp_directory_path() / ("winnav_bench_train_" + std::to_string(getpid()));
  std::optional<train::LocalRanks> children;
  session.ranks = joinRanks(o.nproc, run, children);
  const train::AgentTrainReport r = train::trainAgent(o.data, run, c, session);
  if (children) children->wait();
  if (session.ranks.rank > 0) return;
  std::error_code ec;
  std::filesystem::remove_all(run, ec);
  const double perIteration = r.iterationSeconds / std::max(1, r.iterationsRun);
  const double episodes = static_cast<double>(c.batchSize) * session.ranks.worldSize;
  std::printf("%s, %s profile, %s%s, batch %d x %d rank(s), %d thread(s) each: %.1f episodes/s (%d iterations, "
              "%.1f s; rank 0's phases)\n",
              models::agentKindName(c.agent), enumName(c.profile),
              c.rlWeight > 0 ? "teacher forcing + sampled pass" : "teacher forcing",
              o.noShortcuts ? ", no shortcuts" : "", c.batchSize,
              session.ranks.worldSize, c.threads, episodes / perIteration, r.iterationsRun, r.iterationSeconds);
  std::vector<std::vector<std::string>> rows;
  double timed = 0;
  auto row = [&](const std::string& name, double seconds) {
    char ms[32], share[32];
    std::snprintf(ms, sizeof ms, "%.1f", 1000 * seconds / std::max(1, r.iterationsRun));
    std::snprintf(share, sizeof share, "%.1f", 100 * seconds / std::max(1e-12, r.iterationSeconds));
    rows.push_back({name, ms, share});
  };
  for (const auto& [name, seconds] : r.phases) {
    row(name, seconds);
    timed += seconds;
  }
  row("other (batch choice, log, ...)", std::max(0.0, r.iterationSeconds - timed));
  printTable({"phase", "ms / iteration", "%"}, rows);
}

void benchAgent(const BenchAgentOptions& o) {
  const auto rows = bench::benchAgents(parseEnum<train::Profile>(o.profile, "bench agent", "profile"), o.dim, o.threads,
                                       !o.noShortcuts);
  std::printf("agents, %s profile, %d threads, synthetic R2R-sized inputs (D=%lld)%s\n", o.profile.c_str(), o.threads,
              static_cast<long long>(o.dim), o.noShortcuts ? ", no shortcuts" : "");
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
  trainCmd->add_option("--max-minutes", tr->maxMinutes,
                       "end at a checkpoint after this many minutes (0: no limit); --resume continues exactly")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  trainCmd->add_option("--nproc", tr->nproc,
                       "data-parallel ranks on this machine (c10d/Gloo), each of --batch instructions and --threads "
                       "threads; across machines set RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT as torchrun does")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  trainCmd->callback([tr, trainCmd] {
    tr->iterationsGiven = trainCmd->count("--iterations") > 0;
    trainAgent(*tr);
  });
}

void registerAgentBench(CLI::App& bench) {
  auto bt = std::make_shared<BenchTrainOptions>();
  auto* btCmd = bench.add_subcommand(
      "train", "Real training iterations on a dataset root, timed by phase (default 20 iterations)");
  btCmd->add_option("--data", bt->data, "dataset root")->required();
  btCmd->add_option("--features", bt->features, "feature file, or NAME for ROOT/features/NAME.hdf5")->required();
  addConfigFlags(btCmd, bt->config);
  // What bench train runs without these flags, not train's defaults.
  btCmd->get_option("--iterations")->default_str("20");
  btCmd->get_option("--validate-every")->description("ignored: one validation, at the end, not timed");
  btCmd->add_option("--nproc", bt->nproc, "data-parallel ranks on this machine")->check(CLI::Range(1, 64));
  btCmd->add_flag("--no-shortcuts", bt->noShortcuts,
                  "compute everything the plain way (models/NavAgent.h setShortcuts), to measure what the shortcuts save");
  btCmd->callback([bt, btCmd] { benchTrain(*bt, btCmd->count("--iterations") > 0); });

  auto o = std::make_shared<BenchAgentOptions>();
  auto* cmd = bench.add_subcommand("agent", "Agent step latency (batch 1) and training episodes/s (batch 8)");
  cmd->add_option("--profile", o->profile, "small | medium | paper")->check(CLI::IsMember({"small", "medium", "paper"}));
  cmd->add_option("--dim", o->dim, "feature size D")->check(CLI::Range(1, 4096));
  cmd->add_option("--threads", o->threads, "threads")->check(CLI::Range(1, 256));
  cmd->add_flag("--no-shortcuts", o->noShortcuts, "compute everything the plain way (models/NavAgent.h setShortcuts)");
  cmd->callback([o] { benchAgent(*o); });
}

}  // namespace winnav::cli
