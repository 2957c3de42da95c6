// `winnav locality ...` and `winnav bench locality`: train, evaluate and look at the Locality
// Predictor.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "Commands.h"
#include "ConfigFlags.h"
#include "winnav/bench/ModelBenchmarks.h"
#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/core/Timer.h"
#include "winnav/experiments/BenchTables.h"
#include "winnav/experiments/LocalityTables.h"
#include "winnav/train/LocalityTrainer.h"

namespace winnav::cli {
namespace {

namespace fs = std::filesystem;

struct LocalityTrainOptions {
  std::string data, features, out, grids;
  bool resume = false;
  train::LocalityTrainConfig config;  ///< every other flag (ConfigFlags.h)
  bool epochsGiven = false;
};

struct LocalityEvalOptions {
  std::string data, run, split = "val_unseen", features, labels, perPath;
  bool json = false;
};

/// `--per-path FILE`: one JSON line per path of the split, what scripts/sr_by_map_quality.py
/// joins to the agents' episodes by path id.
void writePerPath(const train::LocalityEvalReport& r, const std::string& file) {
  const auto share = [](int64_t part, int64_t whole) {
    return whole > 0 ? nlohmann::json(static_cast<double>(part) / static_cast<double>(whole)) : nlohmann::json();
  };
  writeFileAtomically(file, [&](std::ostream& out) {
    for (const auto& p : r.byPath) {
      nlohmann::ordered_json j;
      j["ids"] = p.ids;
      j["scan"] = p.scan;
      j["steps"] = p.steps;
      j["cells"] = p.cells;
      j["accuracy"] = share(p.correct, p.cells);
      j["hidden_cells"] = p.hiddenCells;
      j["hidden_accuracy"] = share(p.hiddenCorrect, p.hiddenCells);
      out << j.dump() << '\n';
    }
  });
  std::cerr << "wrote " << r.byPath.size() << " paths of " << r.split << " to " << file << '\n';
}

struct LocalityShowOptions {
  std::string data, run, scan, viewpoint, out, features;
  double headingRad = 0;
};

struct BenchLocalityOptions {
  int32_t grid = 5, threads = 2;
  int64_t dim = 128;
};

void printReport(const train::LocalityEvalReport& r) {
  std::printf("%s\n", experiments::localityCaption(r).c_str());
  std::cout << experiments::localityTable(r).text();
  if (r.byRing.empty()) return;
  std::printf("\nby ring (cells from the agent's; known = cells with ground truth; percent)\n");
  std::cout << experiments::localityRingTable(r).text();
}

std::vector<int32_t> parseGrids(const std::string& text) {
  std::vector<int32_t> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    size_t used = 0;
    int32_t g = 0;
    try {
      g = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    WINNAV_CHECK(used == item.size() && g >= 1 && g <= 63 && g % 2 == 1,
                 "--grids: '", item, "' is not an odd grid size in 1..63");
    out.push_back(g);
  }
  WINNAV_CHECK(!out.empty(), "--grids: empty list");
  return out;
}

void localityTrain(const LocalityTrainOptions& o) {
  const fs::path features = resolveFeatures(o.data, o.features);
  WINNAV_CHECK(o.resume || !features.empty(), "--features is required (a file or a NAME in ROOT/features/)");
  train::LocalityTrainConfig c = o.config;
  if (o.resume && !o.epochsGiven) c.epochs = 0;  // a resume without --epochs keeps the run's count
  if (o.grids.empty()) {
    const Timer timer;
    const auto best = train::trainLocalityPredictor(o.data, features, o.out, c, o.resume, logLine);
    std::printf("best model: %s/best.pt (%.0f s)\n", o.out.c_str(), timer.seconds());
    printReport(best);
    return;
  }
  WINNAV_CHECK(!o.resume, "--grids trains one fresh run per grid; resume each with --grid G --out RUN_DIR/gG");
  std::vector<std::pair<int32_t, train::LocalityEvalReport>> byGrid;
  for (int32_t g : parseGrids(o.grids)) {
    c.grid = g;
    const fs::path run = fs::path(o.out) / ("g" + std::to_string(g));
    byGrid.emplace_back(g, train::trainLocalityPredictor(o.data, features, run, c, false, logLine));
  }
  std::printf("val_unseen by grid size, cell %.2f m (percent), runs in %s/gG\n", c.cellM, o.out.c_str());
  std::cout << experiments::localityGridTable(byGrid).text();
}

void localityEval(const LocalityEvalOptions& o) {
  std::optional<knowledge::LabelRule> labels;
  if (!o.labels.empty()) labels = parseEnum<knowledge::LabelRule>(o.labels, "locality eval", "--labels");
  const auto r =
      train::evaluateLocalityPredictor(o.data, o.run, o.split, resolveFeatures(o.data, o.features), labels);
  if (!o.perPath.empty()) writePerPath(r, o.perPath);
  if (o.json) {
    using Ordered = nlohmann::ordered_json;  // keys in the documented order
    auto metrics = [](const train::LocalityMetrics& m) {
      Ordered j;
      j["accuracy"] = m.accuracy;
      j["hidden_accuracy"] = m.hiddenAccuracy;
      j["miou"] = m.meanIoU;
      j["cells"] = m.cells;
      j["hidden_cells"] = m.hiddenCells;
      return j;
    };
    // What `winnav results collect --locality` needs besides the scores: the run, the data
    // root scored on and the ground-truth rule.
    Ordered j;
    j["run"] = fs::absolute(o.run).lexically_normal().string();
    j["data"] = fs::absolute(o.data).lexically_normal().string();
    j["labels"] = enumName(r.labels);
    j["split"] = r.split;
    j["trajectories"] = r.trajectories;
    j["steps"] = r.steps;
    j["predictor"] = metrics(r.predictor);
    j["prior_only"] = metrics(r.priorOnly);
    j["visible_only"] = metrics(r.visibleOnly);
    j["prior_only_true_room"] = metrics(r.priorTrueRoom);
    j["by_ring"] = Ordered(r.toJson().at("by_ring"));  // LocalityEvalReport::toJson's rings
    std::cout << j.dump() << '\n';
  } else {
    printReport(r);
  }
}

void localityShow(const LocalityShowOptions& o) {
  train::showLocalityPrediction(o.data, o.run, o.scan, o.viewpoint, o.headingRad, o.out,
                                resolveFeatures(o.data, o.features));
  std::cout << "wrote " << o.out << '\n';
}

void benchLocality(const BenchLocalityOptions& o) {
  const auto b = bench::benchLocalityPredictor(o.grid, o.dim, o.threads);
  std::printf("Locality Predictor step (grid %d, D=%lld, %lld parameters, %d threads, CPU)\n", o.grid,
              static_cast<long long>(o.dim), static_cast<long long>(b.parameters), o.threads);
  std::cout << experiments::localityBenchTable(b).text();
}

}  // namespace

void registerLocalityCommands(CLI::App& app) {
  auto* loc = app.add_subcommand("locality", "The Locality Predictor: train, evaluate, show");
  loc->require_subcommand(1);
  auto lt = std::make_shared<LocalityTrainOptions>();
  auto* ltCmd = loc->add_subcommand("train", "Train the Locality Predictor on R2R train trajectories");
  ltCmd->add_option("--data", lt->data, "dataset root")->required();
  ltCmd->add_option("--features", lt->features, "feature file, or NAME for ROOT/features/NAME.hdf5");
  ltCmd->add_option("--grids", lt->grids, "comma-separated grid sizes: one run each into RUN_DIR/gG and one table");
  // Every field of the run's config, with its default and range (train/LocalityTrainConfig.h).
  addConfigFlags(ltCmd, lt->config);
  ltCmd->add_option("--out", lt->out, "run folder")->required();
  ltCmd->add_flag("--resume", lt->resume, "continue the run in --out after its last finished epoch");
  ltCmd->callback([lt, ltCmd] {
    lt->epochsGiven = ltCmd->count("--epochs") > 0;
    localityTrain(*lt);
  });
  auto le = std::make_shared<LocalityEvalOptions>();
  auto* leCmd = loc->add_subcommand("eval", "Accuracy, hidden-cell accuracy and mIoU against the two references");
  leCmd->add_option("--data", le->data, "dataset root")->required();
  leCmd->add_option("--run", le->run, "run folder of locality train")->required();
  leCmd->add_option("--split", le->split, "split")->check(CLI::IsMember({"train", "val_seen", "val_unseen"}));
  leCmd->add_option("--features", le->features, "feature file (default: the run's)");
  leCmd->add_option("--labels", le->labels, "Matterport3D ground truth: nearest or extent (default: the run's)")
      ->check(CLI::IsMember(enumNames<knowledge::LabelRule>()));
  leCmd->add_flag("--json", le->json, "one JSON object");
  leCmd->add_option("--per-path", le->perPath,
                    "also write FILE: per path of the split, one JSON line (ids, scan, steps, known cells, accuracy, "
                    "hidden accuracy), the predictor's score along that path");
  leCmd->callback([le] { localityEval(*le); });
  auto ls = std::make_shared<LocalityShowOptions>();
  auto* lsCmd = loc->add_subcommand("show", "Draw a predicted locality map next to its ground truth");
  lsCmd->add_option("--data", ls->data, "dataset root")->required();
  lsCmd->add_option("--run", ls->run, "run folder of locality train")->required();
  lsCmd->add_option("--scan", ls->scan, "scan")->required();
  lsCmd->add_option("--viewpoint", ls->viewpoint, "viewpoint id")->required();
  lsCmd->add_option("--heading", ls->headingRad, "agent heading, radians (rounded to 30 degrees)");
  lsCmd->add_option("--features", ls->features, "feature file (default: the run's)");
  lsCmd->add_option("--out", ls->out, "output PNG")->required();
  lsCmd->callback([ls] { localityShow(*ls); });
}

void registerLocalityBench(CLI::App& bench) {
  auto o = std::make_shared<BenchLocalityOptions>();
  auto* cmd = bench.add_subcommand("locality", "Locality Predictor step latency (batch 1) and throughput (batch 32)");
  cmd->add_option("--grid", o->grid, "grid size (odd)")->check(CLI::Range(1, 63));
  cmd->add_option("--dim", o->dim, "feature size D")->check(CLI::Range(1, 4096));
  cmd->add_option("--threads", o->threads, "threads")->check(CLI::Range(1, 64));
  cmd->callback([o] { benchLocality(*o); });
}

}  // namespace winnav::cli
