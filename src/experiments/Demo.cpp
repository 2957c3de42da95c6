#include "winnav/experiments/Demo.h"

#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/core/Timer.h"
#include "winnav/experiments/ResultsFile.h"
#include "winnav/experiments/ResultsTable.h"
#include "winnav/experiments/Scores.h"
#include "winnav/io/JsonReader.h"
#include "winnav/models/AgentKind.h"
#include "winnav/train/AgentTrainer.h"
#include "winnav/train/LocalityTrainer.h"

namespace winnav::experiments {
namespace {

namespace fs = std::filesystem;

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

/// REVERIE scores with the biggest box's grounding in place of the head's: navigation is the same.
train::AgentScores biggestBoxScores(const train::AgentScores& s) {
  train::AgentScores r = s;
  for (auto& [key, value] : r.summary) {
    if (key == "rgs" || key == "rgspl") value = s.get(key + "_biggest");
  }
  return r;
}

}  // namespace

DemoResult runDemo(const DemoOptions& o, const DemoSteps& steps, const fs::path& winnav, const ProgressFn& progress) {
  const Timer timer;
  auto log = [&](const std::string& line) {
    if (progress) progress(line);
  };
  const fs::path out = o.out;
  fs::create_directories(out);
  const bool procedural = o.data.empty();
  const std::string root = procedural ? (out / "world").string() : o.data;
  // The paper's main table: each agent with the predicted map, and WIN + STP on the GT map.
  struct AgentSpec {
    train::MapSource mapSource;
    std::string agent, map, label;  // names as the CLI and results.json spell them
    AgentSpec(models::AgentKind k, train::MapSource m, std::string l)
        : mapSource(m), agent(enumName(k)), map(enumName(m)), label(std::move(l)) {}
  };
  using models::AgentKind;
  using train::MapSource;
  const bool reverie = o.task == io::Task::kReverie;
  std::vector<AgentSpec> specs = {
      {AgentKind::kVlnBert, MapSource::kPredicted, models::agentKindLabel(AgentKind::kVlnBert)},
      {AgentKind::kWinVlnBert, MapSource::kPredicted, models::agentKindLabel(AgentKind::kWinVlnBert)},
      {AgentKind::kTdStp, MapSource::kPredicted, models::agentKindLabel(AgentKind::kTdStp)},
      {AgentKind::kWinStp, MapSource::kPredicted, models::agentKindLabel(AgentKind::kWinStp)}};
  if (!reverie) {
    specs.emplace_back(AgentKind::kWinStp, MapSource::kGroundTruth,
                       std::string(models::agentKindLabel(AgentKind::kWinStp)) + " (gt map)");
  }
  // REVERIE's runs beside R2R's in one --out: the locality predictor is the same.
  const fs::path runsDir = reverie ? out / "runs" / "reverie" : out / "runs";
  auto runDir = [&](const AgentSpec& s, uint64_t seed) {
    return runsDir / (s.agent + (s.mapSource == MapSource::kPredicted ? "" : "-" + s.map)) /
           ("seed" + std::to_string(seed));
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
  auto stage = [&](const std::string& what) { log("\n== " + what + "  (" + fixed(timer.seconds(), 0) + " s so far)"); };
  if (procedural) {
    if (fs::exists(fs::path(root) / "world.json")) {
      stage("world: reusing " + root);
    } else {
      stage("world: generating the default procedural world into " + root);
      steps.generateWorld(root, o.seed);
    }
  }
  const fs::path features = procedural ? fs::path(root) / "features" / "sem.hdf5" : out / "features" / "sem.hdf5";
  if (fs::exists(features)) {
    stage("features: reusing " + features.string());
  } else {
    stage("features: semantic view features (default noise) -> " + features.string());
    fs::create_directories(features.parent_path());
    steps.buildFeatures(root, features);
  }
  if (procedural) {
    stage("knowledge: Locality Knowledge from the labelled graphs");
    steps.buildKnowledge(root);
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
  // REVERIE: the STP agents' own trajectories with the biggest box of the stop viewpoint.
  const std::vector<size_t> biggestBoxOf = reverie ? std::vector<size_t>{2, 3} : std::vector<size_t>{};
  for (const size_t i : biggestBoxOf) rows.push_back({specs[i].label + ", then the biggest box", {}});
  std::vector<RunRecord> records;
  std::vector<TrainJob> jobs;
  for (int32_t k = 0; k < o.seeds; ++k) {
    const uint64_t seed = o.seed + static_cast<uint64_t>(k);
    for (const std::string split : {"val_seen", "val_unseen"}) rows[0].add(scoreRandom(root, split, seed, o.task));
    // The slowest (STP) runs first, so the short ones fill the cores at the end.
    for (const size_t i : {size_t{3}, size_t{4}, size_t{2}, size_t{0}, size_t{1}}) {
      if (i >= specs.size()) continue;
      const AgentSpec& s = specs[i];
      const fs::path run = runDir(s, seed);
      if (fs::exists(run / "report.json")) continue;  // finished earlier
      TrainJob j{s.label + " seed " + std::to_string(seed), run,
                 {"train", "--data", root, "--features", features.string(), "--agent", s.agent, "--map", s.map,
                  "--locality", locality.string(), "--seed", std::to_string(seed), "--iterations",
                  std::to_string(iterations), "--validate-every", std::to_string(validateEvery), "--out",
                  run.string()}};
      if (reverie) {
        j.args.push_back("--task");
        j.args.push_back("reverie");
      }
      if (fs::exists(run / "last.json")) j.args.push_back("--resume");
      jobs.push_back(j);
    }
  }
  const int32_t parallel = o.jobs > 0 ? o.jobs
                                      : std::clamp(static_cast<int32_t>(std::thread::hardware_concurrency()), 1, 5);
  stage("agents: " + std::to_string(jobs.size()) + " training runs of " + std::to_string(iterations) +
        " iterations, " + std::to_string(parallel) + " at a time");
  runTrainJobs(jobs, parallel, winnav, log);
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
      records.push_back(readRunRecord(run, s.label));
      const auto ref = std::find(biggestBoxOf.begin(), biggestBoxOf.end(), i);
      if (ref != biggestBoxOf.end()) {
        for (const train::AgentScores& sc : {seen, unseen}) rows[specs.size() + 1 + (ref - biggestBoxOf.begin())].add(biggestBoxScores(sc));
      }
    }
  }
  const std::string task = reverie ? "REVERIE" : "R2R";
  const std::string units = reverie ? "SR/OSR/SPL/RGS/RGSPL percent" : "TL/NE metres, SR/SPL/nDTW percent";
  DemoResult result;
  result.caption = task + " on " + (procedural ? std::string("the procedural world") : root) + ", " +
                   std::to_string(o.seeds) + " seed(s), " + std::to_string(iterations) + " iterations, locality map " +
                   mapSize + " (" + units + ")";
  result.table = resultsTable(rows, {"val_seen", "val_unseen"}, o.task);
  std::ostringstream md;
  md << "# winnav demo: " << (procedural ? "procedural world" : root) << "\n\n"
     << task << " metrics (" << units << ") of best.pt (model selection on val_unseen SPL), "
     << o.seeds << " seed(s)" << (o.seeds > 1 ? ", mean ± std" : "") << ", " << iterations
     << " iterations, locality map " << mapSize << ".\n\n"
     << result.table.markdown();
  const std::string prefix = reverie ? "reverie_" : "";
  writeFileAtomically(out / (prefix + "results.md"), md.str());
  // The docs/results/ schema (ResultsFile.h), so `winnav results table` reads it and a copy
  // under docs/results/ feeds a README table.
  io::Json results = resultsJson(reverie ? "demo_reverie" : "demo", result.caption, records);
  results["data"] = root;
  writeFileAtomically(out / (prefix + "results.json"), results.dump(1) + "\n");
  result.seconds = timer.seconds();
  return result;
}

}  // namespace winnav::experiments
