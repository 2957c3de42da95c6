// `winnav train`, `winnav agent run --run`, `winnav demo` and `winnav bench agent`: the
// navigation agents from training to the paper's main table.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "Commands.h"
#include "winnav/agents/RuleAgents.h"
#include "winnav/core/Error.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/eval/TaskData.h"
#include "winnav/io/JsonReader.h"
#include "winnav/models/NavAgent.h"
#include "winnav/train/AgentTrainer.h"
#include "winnav/train/LocalityTrainer.h"

namespace winnav::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void log(const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); }

fs::path featuresPath(const std::string& root, const std::string& name) {
  const fs::path p(name);
  if (name.empty() || p.has_parent_path() || p.has_extension()) return p;
  return fs::path(root) / "features" / (name + ".hdf5");
}

const std::vector<std::string> kMetrics = {"tl", "ne", "sr", "spl", "ndtw"};

// mean ± std (sample std over seeds; a single seed prints the value alone).
std::string meanStd(const std::vector<double>& v, int digits) {
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  if (v.size() < 2) return fixed(mean, digits);
  double var = 0;
  for (double x : v) var += (x - mean) * (x - mean);
  return fixed(mean, digits) + " ± " + fixed(std::sqrt(var / static_cast<double>(v.size() - 1)), digits);
}

// One row of the results table: per split and metric, one value per seed.
struct ResultRow {
  std::string label;
  std::map<std::string, std::map<std::string, std::vector<double>>> values;  // split -> metric -> seeds
  void add(const train::AgentScores& s) {
    for (const std::string& m : kMetrics) values[s.split][m].push_back(s.get(m));
  }
};

train::AgentScores scoreRandom(const std::string& root, const std::string& split, uint64_t seed) {
  const eval::TaskData data = eval::TaskData::load(root, io::Task::kR2R, split);
  const auto preds = agents::runRuleAgent(agents::RuleAgent::kRandom, data, seed);
  const eval::EvalReport r = eval::evaluate(data.episodes, data.graphs, preds, nullptr, "random");
  train::AgentScores s;
  s.split = split;
  s.episodes = static_cast<int64_t>(preds.size());
  s.summary = r.summary();
  return s;
}

void printResults(const std::vector<ResultRow>& rows, const std::vector<std::string>& splits, std::ostream* md) {
  std::vector<std::string> header{"agent"};
  for (const std::string& sp : splits) {
    for (const std::string& m : kMetrics) {
      std::string name = m == "ndtw" ? "nDTW" : m == "tl" ? "TL" : m == "ne" ? "NE" : m == "sr" ? "SR" : "SPL";
      header.push_back(sp + " " + name);
    }
  }
  std::vector<std::vector<std::string>> table;
  for (const ResultRow& r : rows) {
    std::vector<std::string> line{r.label};
    for (const std::string& sp : splits) {
      for (const std::string& m : kMetrics) {
        const auto it = r.values.find(sp);
        line.push_back(it == r.values.end() ? "-" : meanStd(it->second.at(m), m == "tl" || m == "ne" ? 2 : 1));
      }
    }
    table.push_back(line);
  }
  printTable(header, table);
  if (md == nullptr) return;
  *md << "|";
  for (const auto& h : header) *md << " " << h << " |";
  *md << "\n|";
  for (size_t i = 0; i < header.size(); ++i) *md << (i == 0 ? "---|" : "---:|");
  *md << "\n";
  for (const auto& line : table) {
    *md << "|";
    for (const auto& cell : line) *md << " " << cell << " |";
    *md << "\n";
  }
}

// One `winnav train` child process of the demo.
struct TrainJob {
  std::string label;
  fs::path run;
  std::vector<std::string> args;  // after "winnav"
};

std::string lastLine(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// Runs the jobs `parallel` at a time as child processes of this executable (each single-threaded,
// with its own RNG, so a run is the same whether alone or beside others), output in RUN/train.log,
// printing the latest progress line of every running job each 30 s. Throws naming the log of
// the first job that failed.
void runTrainJobs(const std::vector<TrainJob>& jobs, int32_t parallel) {
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  WINNAV_CHECK(n > 0, "demo: cannot find the winnav executable (/proc/self/exe)");
  self[n] = '\0';
  struct Running {
    pid_t pid;
    size_t job;
  };
  std::vector<Running> running;
  size_t next = 0;
  auto lastReport = Clock::now();
  std::string failure;
  while ((next < jobs.size() && failure.empty()) || !running.empty()) {
    while (failure.empty() && next < jobs.size() && static_cast<int32_t>(running.size()) < parallel) {
      const TrainJob& j = jobs[next];
      fs::create_directories(j.run);
      const std::string logFile = (j.run / "train.log").string();
      posix_spawn_file_actions_t fa;
      posix_spawn_file_actions_init(&fa);
      posix_spawn_file_actions_addopen(&fa, 1, logFile.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      posix_spawn_file_actions_adddup2(&fa, 1, 2);
      std::vector<std::string> argv{self};
      argv.insert(argv.end(), j.args.begin(), j.args.end());
      std::vector<char*> cargv;
      for (auto& a : argv) cargv.push_back(a.data());
      cargv.push_back(nullptr);
      pid_t pid = 0;
      const int rc = posix_spawn(&pid, self, &fa, nullptr, cargv.data(), environ);
      posix_spawn_file_actions_destroy(&fa);
      WINNAV_CHECK(rc == 0, "demo: cannot start ", self, " for ", j.label);
      std::fprintf(stderr, "  started %s (log: %s)\n", j.label.c_str(), logFile.c_str());
      running.push_back({pid, next++});
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    for (size_t k = 0; k < running.size();) {
      int status = 0;
      if (waitpid(running[k].pid, &status, WNOHANG) == running[k].pid) {
        const TrainJob& j = jobs[running[k].job];
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        std::fprintf(stderr, "  %s %s\n", ok ? "finished" : "FAILED", j.label.c_str());
        if (!ok && failure.empty()) {
          failure = j.label + " failed: " + lastLine(j.run / "train.log") + " (log: " + (j.run / "train.log").string() + ")";
        }
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
      } else {
        ++k;
      }
    }
    if (secondsSince(lastReport) > 30) {
      lastReport = Clock::now();
      for (const Running& r : running) {
        std::fprintf(stderr, "  %-22s %s\n", jobs[r.job].label.c_str(), lastLine(jobs[r.job].run / "train.log").c_str());
      }
    }
  }
  WINNAV_CHECK(failure.empty(), "demo: ", failure);
}

train::AgentScores scoresFromJson(const io::Json& j, const std::string& file) {
  const io::JsonWhere where(file);
  train::AgentScores s;
  s.split = io::asString(io::requireField(j, "split", where), where.field("split"));
  s.episodes = io::asInt(io::requireField(j, "episodes", where), where.field("episodes"));
  for (const char* m : {"tl", "ne", "sr", "osr", "spl", "ndtw", "sdtw", "cls"}) {
    s.summary.emplace_back(m, io::asFiniteNumber(io::requireField(j, m, where), where.field(m)));
  }
  return s;
}

}  // namespace

void trainAgent(const TrainOptions& o) {
  train::AgentTrainConfig c;
  c.agent = o.agent;
  c.map = o.map;
  c.profile = o.profile;
  c.device = o.device;
  c.features = featuresPath(o.data, o.features);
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
  const train::AgentTrainReport r = train::trainAgent(o.data, o.out, c, o.resume, log);
  std::printf("best model: %s/best.pt (iteration %d, %.0f s)\n", o.out.c_str(), r.bestIteration, r.seconds);
  const bool otherMap = models::usesLocality(models::parseAgentKind(r.config.agent)) && r.config.map != "predicted";
  ResultRow row{r.config.agent + (otherMap ? " (" + r.config.map + " map)" : ""), {}};
  row.add(r.valSeen);
  row.add(r.valUnseen);
  printResults({row}, {"val_seen", "val_unseen"}, nullptr);
}

namespace {

/// The "train" object of the config.json an earlier demo left in `run`, or nothing where there is none.
template <class Config>
std::optional<Config> earlierConfig(const fs::path& run) {
  const fs::path file = run / "config.json";
  if (!fs::exists(file)) return std::nullopt;
  const io::Json j = io::readJsonFile(file);
  return Config::fromJson(io::requireField(j, "train", io::JsonWhere(file.string())), file.string());
}

/// An earlier demo's run in `run` is reused (finished) or resumed: refuse one trained for another
/// number of iterations, which would otherwise enter the table under this demo's budget.
void requireSameIterations(const fs::path& run, int32_t iterations) {
  if (const auto had = earlierConfig<train::AgentTrainConfig>(run)) {
    WINNAV_CHECK(had->iterations == iterations, (run / "config.json").string(), ": train.iterations is ",
                 had->iterations, " but this demo trains ", iterations, " (pass --iterations ", had->iterations,
                 " to reuse it, or another --out)");
  }
}

/// The WIN runs in an earlier demo's --out were trained on the predictor in `locality`: refuse one
/// of another grid size rather than mix two map sizes in one table.
void requireSameGrid(const fs::path& locality, int32_t grid) {
  if (const auto had = earlierConfig<train::LocalityTrainConfig>(locality)) {
    WINNAV_CHECK(had->grid == grid, (locality / "config.json").string(), ": train.grid is ", had->grid,
                 " but this demo maps ", grid, "x", grid, " (pass --grid ", had->grid, " to reuse it, or another --out)");
  }
}

}  // namespace

void demo(const DemoOptions& o) {
  const auto t0 = Clock::now();
  const fs::path out = o.out;
  fs::create_directories(out);
  const bool procedural = o.data.empty();
  const std::string root = procedural ? (out / "world").string() : o.data;
  struct AgentSpec {
    std::string agent, map, label;
  };
  const std::vector<AgentSpec> specs = {{"vlnbert", "predicted", "VLN-BERT"},
                                        {"win-vlnbert", "predicted", "WIN + VLN-BERT"},
                                        {"tdstp", "predicted", "TD-STP"},
                                        {"win-stp", "predicted", "WIN + STP"},
                                        {"win-stp", "gt", "WIN + STP (gt map)"}};
  auto runDir = [&](const AgentSpec& s, uint64_t seed) {
    return out / "runs" / (s.agent + (s.map == "predicted" ? "" : "-" + s.map)) / ("seed" + std::to_string(seed));
  };
  // R2R's train split is about 4x the procedural one, and 600 iterations are a third of an epoch
  // of it: on Matterport3D the STP agents still gain 7 SR points from 1500 to 3000 (README, Results).
  const int32_t iterations = o.iterations > 0 ? o.iterations : (procedural ? 600 : 3000);
  // Every 750 iterations (twice in short runs): a longer run validates where its first 1500 did,
  // so extending a finished run with train --resume equals training it at the longer length.
  const int32_t validateEvery = std::clamp(iterations / 2, 1, 750);
  // Matterport3D: R2R's viewpoints are 2.25 m apart, so a 5x5 map of 0.5 m cells (+-1.25 m) rarely
  // reaches the next viewpoint's room, and the GT-map WIN + STP only draws level with TD-STP at
  // 3000 iterations; 9x9 (+-2.25 m, the odd size nearest the paper's final g = 10) beats it
  // (README, Results). The procedural houses keep SPEC's default 5x5.
  const int32_t grid = o.grid > 0 ? o.grid : (procedural ? 5 : 9);
  WINNAV_CHECK(grid % 2 == 1, "--grid: ", grid, " is not odd (the agent sits in the centre cell)");
  const std::string mapSize = std::to_string(grid) + "x" + std::to_string(grid);
  const fs::path locality = out / "runs" / "locality";
  requireSameGrid(locality, grid);  // before any work, so a mismatch costs nothing
  for (int32_t k = 0; k < o.seeds; ++k) {
    for (const AgentSpec& s : specs) requireSameIterations(runDir(s, o.seed + static_cast<uint64_t>(k)), iterations);
  }
  auto stage = [&](const std::string& what) {
    std::fprintf(stderr, "\n== %s  (%.0f s so far)\n", what.c_str(), secondsSince(t0));
  };
  if (procedural) {
    if (fs::exists(fs::path(root) / "world.json")) {
      stage("world: reusing " + root);
    } else {
      stage("world: generating the default procedural world into " + root);
      WorldGenerateOptions w;
      w.out = root;
      w.seed = o.seed;
      worldGenerate(w);
    }
  }
  const fs::path features = procedural ? fs::path(root) / "features" / "sem.hdf5" : out / "features" / "sem.hdf5";
  if (fs::exists(features)) {
    stage("features: reusing " + features.string());
  } else {
    stage("features: semantic view features (default noise) -> " + features.string());
    fs::create_directories(features.parent_path());
    FeaturesBuildOptions f;
    f.data = root;
    f.out = features;
    featuresBuild(f);
  }
  if (procedural) {
    stage("knowledge: Locality Knowledge from the labelled graphs");
    KnowledgeBuildOptions k;
    k.data = root;
    knowledgeBuild(k);
  }
  {
    const bool resume = fs::exists(locality / "last.json");  // an earlier demo's run, finished or not
    train::LocalityTrainConfig lc;
    lc.grid = grid;
    stage(std::string("locality predictor: ") + (resume ? "resuming" : "training") + " (" + mapSize + ", " +
          fixed(lc.cellM, 1) + " m) -> " + locality.string());
    lc.epochs = procedural ? 4 : 3;
    lc.seed = o.seed;
    train::trainLocalityPredictor(root, features, locality, lc, resume, log);
  }
  std::vector<ResultRow> rows;
  rows.push_back({"random walk", {}});
  for (const auto& s : specs) rows.push_back({s.label, {}});
  io::Json runs = io::Json::array();
  std::vector<TrainJob> jobs;
  for (int32_t k = 0; k < o.seeds; ++k) {
    const uint64_t seed = o.seed + static_cast<uint64_t>(k);
    for (const std::string split : {"val_seen", "val_unseen"}) rows[0].add(scoreRandom(root, split, seed));
    // The slowest (STP) runs first, so the short ones fill the cores at the end.
    for (const size_t i : {size_t{3}, size_t{4}, size_t{2}, size_t{0}, size_t{1}}) {
      const AgentSpec& s = specs[i];
      const fs::path run = runDir(s, seed);
      if (fs::exists(run / "report.json")) continue;  // finished earlier
      TrainJob j{s.label + " seed " + std::to_string(seed), run,
                 {"train", "--data", root, "--features", features.string(), "--agent", s.agent, "--map", s.map,
                  "--locality", locality.string(), "--seed", std::to_string(seed), "--iterations",
                  std::to_string(iterations), "--validate-every", std::to_string(validateEvery), "--out",
                  run.string()}};
      if (fs::exists(run / "last.json")) j.args.push_back("--resume");
      jobs.push_back(j);
    }
  }
  const int32_t parallel = o.jobs > 0 ? o.jobs
                                      : std::clamp(static_cast<int32_t>(std::thread::hardware_concurrency()), 1, 5);
  stage("agents: " + std::to_string(jobs.size()) + " training runs of " + std::to_string(iterations) +
        " iterations, " + std::to_string(parallel) + " at a time");
  runTrainJobs(jobs, parallel);
  for (int32_t k = 0; k < o.seeds; ++k) {
    const uint64_t seed = o.seed + static_cast<uint64_t>(k);
    for (size_t i = 0; i < specs.size(); ++i) {
      const AgentSpec& s = specs[i];
      const fs::path run = runDir(s, seed);
      const fs::path file = run / "report.json";
      const io::Json r = io::readJsonFile(file);
      const io::JsonWhere where(file.string());
      const train::AgentScores seen = scoresFromJson(io::requireField(r, "val_seen", where), file.string());
      const train::AgentScores unseen = scoresFromJson(io::requireField(r, "val_unseen", where), file.string());
      rows[i + 1].add(seen);
      rows[i + 1].add(unseen);
      runs.push_back({{"agent", s.agent}, {"map", s.map}, {"seed", seed}, {"run", run.string()}, {"report", r}});
    }
  }
  std::ofstream md(out / "results.md");
  md << "# winnav demo: " << (procedural ? "procedural world" : root) << "\n\n"
     << "R2R metrics (TL, NE in metres; SR, SPL, nDTW in percent) of best.pt (model selection on val_unseen SPL), "
     << o.seeds << " seed(s)" << (o.seeds > 1 ? ", mean ± std" : "") << ", " << iterations
     << " iterations, locality map " << mapSize << ".\n\n";
  std::printf("\nR2R on %s, %d seed(s), %d iterations, locality map %s (TL/NE metres, SR/SPL/nDTW percent)\n",
              procedural ? "the procedural world" : root.c_str(), o.seeds, iterations, mapSize.c_str());
  printResults(rows, {"val_seen", "val_unseen"}, &md);
  const io::Json results{{"data", root}, {"seeds", o.seeds}, {"iterations", iterations}, {"grid", grid}, {"runs", runs}};
  std::ofstream(out / "results.json") << results.dump(1) << "\n";
  std::printf("wrote %s/results.md and results.json (%.0f s in all)\n", out.string().c_str(), secondsSince(t0));
}

void benchAgent(const BenchAgentOptions& o) {
  const auto rows = train::benchAgents(o.profile, o.dim, o.threads);
  std::printf("agents, %s profile, %d threads, synthetic R2R-sized inputs (D=%lld)\n", o.profile.c_str(), o.threads,
              static_cast<long long>(o.dim));
  double ref = 0;
  std::vector<std::vector<std::string>> table;
  for (const auto& r : rows) {
    if (r.agent == "tdstp") ref = r.stepMs;
  }
  for (const auto& r : rows) {
    table.push_back({r.agent, std::to_string(r.parameters), fixed(r.stepMs, 2), fixed(r.stepMs / ref, 2) + "x",
                     fixed(r.trainEpisodesPerS, 1)});
  }
  printTable({"agent", "parameters", "step ms (batch 1)", "vs TD-STP", "train episodes/s (batch 8)"}, table);
}

}  // namespace winnav::cli
