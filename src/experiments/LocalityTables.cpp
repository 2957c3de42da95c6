#include "winnav/experiments/LocalityTables.h"

namespace winnav::experiments {
namespace {

std::vector<std::pair<std::string, train::LocalityMetrics>> methods(const train::LocalityEvalReport& r) {
  return {{"predictor", r.predictor},
          {"prior-only", r.priorOnly},
          {"visible-only", r.visibleOnly},
          {"(prior-only, true room)", r.priorTrueRoom}};
}

std::vector<std::string> metricRow(const std::string& name, const train::LocalityMetrics& m) {
  return {name, fixed(100 * m.accuracy, 1), fixed(100 * m.hiddenAccuracy, 1), fixed(100 * m.meanIoU, 1)};
}

}  // namespace

std::string localityCaption(const train::LocalityEvalReport& r) {
  return r.split + ": " + std::to_string(r.trajectories) + " trajectories, " + std::to_string(r.steps) +
         " steps (percent; hidden = cells not visible from the viewpoint)";
}

Table localityTable(const train::LocalityEvalReport& r) {
  Table table{{"method", "accuracy", "hidden acc", "mIoU"}, {}};
  for (const auto& [name, m] : methods(r)) table.rows.push_back(metricRow(name, m));
  return table;
}

Table localityRingTable(const train::LocalityEvalReport& r) {
  Table table{{"ring", "known", "predictor acc", "hidden acc", "mIoU", "prior-only acc", "mIoU", "visible-only acc",
               "mIoU"},
              {}};
  for (const train::LocalityRing& k : r.byRing) {
    table.rows.push_back({std::to_string(k.ring), fixed(100 * k.knownShare(), 1), fixed(100 * k.predictor.accuracy, 1),
                          k.predictor.hiddenCells > 0 ? fixed(100 * k.predictor.hiddenAccuracy, 1) : "-",
                          fixed(100 * k.predictor.meanIoU, 1),
                          fixed(100 * k.priorOnly.accuracy, 1), fixed(100 * k.priorOnly.meanIoU, 1),
                          fixed(100 * k.visibleOnly.accuracy, 1), fixed(100 * k.visibleOnly.meanIoU, 1)});
  }
  return table;
}

Table localityGridTable(const std::vector<std::pair<int32_t, train::LocalityEvalReport>>& byGrid) {
  Table table{{"grid", "method", "accuracy", "hidden acc", "mIoU"}, {}};
  for (const auto& [g, r] : byGrid) {
    for (const auto& [name, m] : methods(r)) {
      auto row = metricRow(name, m);
      row.insert(row.begin(), std::to_string(g) + "x" + std::to_string(g));
      table.rows.push_back(row);
    }
  }
  return table;
}

}  // namespace winnav::experiments
