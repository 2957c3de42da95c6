// `winnav locality ...` and `winnav bench locality`: train, evaluate and look at the Locality
// Predictor.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "Commands.h"
#include "winnav/core/Error.h"
#include "winnav/train/LocalityTrainer.h"

namespace winnav::cli {
namespace {

namespace fs = std::filesystem;

// A features argument: a file path as given, or a bare NAME for ROOT/features/NAME.hdf5.
fs::path resolveFeatures(const std::string& root, const std::string& name) {
  if (name.empty()) return {};
  const fs::path p(name);
  if (p.has_parent_path() || p.has_extension()) return p;
  return fs::path(root) / "features" / (name + ".hdf5");
}

void log(const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); }

std::vector<std::string> metricRow(const std::string& name, const train::LocalityMetrics& m) {
  return {name, fixed(100 * m.accuracy, 1), fixed(100 * m.hiddenAccuracy, 1), fixed(100 * m.meanIoU, 1)};
}

void printReport(const train::LocalityEvalReport& r) {
  std::printf("%s: %lld trajectories, %lld steps (percent; hidden = cells not visible from the viewpoint)\n",
              r.split.c_str(), static_cast<long long>(r.trajectories), static_cast<long long>(r.steps));
  printTable({"method", "accuracy", "hidden acc", "mIoU"},
             {metricRow("predictor", r.predictor), metricRow("prior-only", r.priorOnly),
              metricRow("visible-only", r.visibleOnly), metricRow("(prior-only, true room)", r.priorTrueRoom)});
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

}  // namespace

void localityTrain(const LocalityTrainOptions& o) {
  const fs::path features = resolveFeatures(o.data, o.features);
  WINNAV_CHECK(o.resume || !features.empty(), "--features is required (a file or a NAME in ROOT/features/)");
  train::LocalityTrainConfig c;
  c.grid = o.grid;
  c.cellM = o.cellM;
  if (o.epochs > 0) c.epochs = o.epochs;
  if (o.resume && o.epochs <= 0) c.epochs = 0;  // a resume without --epochs keeps the run's count
  if (o.hidden > 0) c.hiddenDim = o.hidden;
  c.maxTrainPaths = o.maxTrainPaths;
  c.seed = o.seed;
  if (o.grids.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto best = train::trainLocalityPredictor(o.data, features, o.out, c, o.resume, log);
    std::printf("best model: %s/best.pt (%.0f s)\n", o.out.c_str(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    printReport(best);
    return;
  }
  WINNAV_CHECK(!o.resume, "--grids trains one fresh run per grid; resume each with --grid G --out RUN_DIR/gG");
  std::vector<std::vector<std::string>> rows;
  for (int32_t g : parseGrids(o.grids)) {
    c.grid = g;
    const fs::path run = fs::path(o.out) / ("g" + std::to_string(g));
    const auto r = train::trainLocalityPredictor(o.data, features, run, c, false, log);
    for (const auto& [name, m] : {std::pair<std::string, train::LocalityMetrics>{"predictor", r.predictor},
                                  {"prior-only", r.priorOnly},
                                  {"visible-only", r.visibleOnly},
                                  {"(prior-only, true room)", r.priorTrueRoom}}) {
      auto row = metricRow(name, m);
      row.insert(row.begin(), std::to_string(g) + "x" + std::to_string(g));
      rows.push_back(row);
    }
  }
  std::printf("val_unseen by grid size, cell %.2f m (percent), runs in %s/gG\n", o.cellM, o.out.c_str());
  printTable({"grid", "method", "accuracy", "hidden acc", "mIoU"}, rows);
}

void localityEval(const LocalityEvalOptions& o) {
  const auto r = train::evaluateLocalityPredictor(o.data, o.run, o.split, resolveFeatures(o.data, o.features));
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
    Ordered j;
    j["split"] = r.split;
    j["trajectories"] = r.trajectories;
    j["steps"] = r.steps;
    j["predictor"] = metrics(r.predictor);
    j["prior_only"] = metrics(r.priorOnly);
    j["visible_only"] = metrics(r.visibleOnly);
    j["prior_only_true_room"] = metrics(r.priorTrueRoom);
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
  const auto b = train::benchLocalityPredictor(o.grid, o.dim, o.threads);
  std::printf("Locality Predictor step (grid %d, D=%lld, %lld parameters, %d threads, CPU)\n", o.grid,
              static_cast<long long>(o.dim), static_cast<long long>(b.parameters), o.threads);
  printTable({"case", "ms/step", "steps/s", "vs batch 1"},
             {{"batch 1 (robot)", fixed(b.batch1Ms, 3), fixed(b.batch1StepsPerS, 0), "1.0x"},
              {"batch 32 (training/eval)", fixed(32000.0 / b.batch32StepsPerS, 3), fixed(b.batch32StepsPerS, 0),
               fixed(b.batch32StepsPerS / b.batch1StepsPerS, 1) + "x"}});
}

}  // namespace winnav::cli
