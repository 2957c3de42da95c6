#pragma once
/// `winnav demo`, the main job: world → semantic features → Locality Knowledge → Locality
/// Predictor → the four agents (and WIN + STP on the ground-truth map), several seeds each,
/// trained as child processes → one results table (results.md, results.json in the output
/// folder). A rerun reuses what an earlier demo left in the output folder: the world and the
/// features when present, finished runs (report.json), and resumes unfinished ones.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "winnav/experiments/Table.h"
#include "winnav/io/Episodes.h"
#include "winnav/experiments/TrainJobs.h"

namespace winnav::experiments {

struct DemoOptions {
  std::string data;              ///< empty: a freshly generated default procedural world
  std::string out = "build/demo";
  int32_t iterations = 0;        ///< per agent; 0: the demo's default
  int32_t seeds = 1;
  int32_t jobs = 0;              ///< training runs at a time; 0: the number of cores (at most 5)
  int32_t grid = 0;              ///< locality map cells per side; 0: 5 on the procedural world, 9 with --data
  uint64_t seed = 0;
  /// R2R: the paper's main table. REVERIE: the four agents with object tokens and the
  /// grounding head (runs under runs/reverie/), beside the random walk and each STP agent's
  /// trajectories grounded by the biggest box; reverie_results.md / .json.
  io::Task task = io::Task::kR2R;
};

/// The demo's first steps, each a CLI command of its own (`world generate`, `features build`,
/// `knowledge build`) whose report the demo shows as that command does; the CLI passes them in.
struct DemoSteps {
  /// Writes the default procedural world of `seed` as a dataset root into `root`.
  std::function<void(const std::filesystem::path& root, uint64_t seed)> generateWorld;
  /// Writes the semantic view features (default noise and seed) of `root` to the file `out`.
  std::function<void(const std::filesystem::path& root, const std::filesystem::path& out)> buildFeatures;
  /// Writes the Locality Knowledge of `root` from its labelled graphs into ROOT/knowledge.
  std::function<void(const std::filesystem::path& root)> buildKnowledge;
};

/// What the demo shows at the end; results.md and results.json are written by then.
struct DemoResult {
  std::string caption;  ///< "R2R on <world>, N seed(s), N iterations, locality map GxG (units)"
  Table table;          ///< random walk and the agent rows, val_seen and val_unseen
  double seconds = 0;   ///< the whole demo, wall clock
};

/// Runs the demo into `options.out`; `winnav` is the executable the agents' `winnav train`
/// children run. Progress lines (stages, child processes, the predictor's epochs) go to
/// `progress`. Before any work, throws Error where an earlier demo's runs in the output folder
/// were trained for another number of iterations or another grid; afterwards, naming the
/// first failed step or training run.
DemoResult runDemo(const DemoOptions& options, const DemoSteps& steps, const std::filesystem::path& winnav,
                   const ProgressFn& progress);

}  // namespace winnav::experiments
