#include "LocalityScoring.h"

#include <algorithm>
#include <set>

#include "winnav/core/Error.h"
#include "winnav/knowledge/Adjacency.h"
#include "winnav/knowledge/LabelKnowledge.h"
#include "winnav/knowledge/LocalityMap.h"

namespace winnav::train::detail {
namespace fs = std::filesystem;

Prior buildPrior(const fs::path& root, const LocalityWorld& w, const PathSplit& train) {
  Prior p;
  const int64_t cells = w.data.cells;
  std::vector<int64_t> same(cells, 0), none(cells, 0), known(cells, 0), centreCount(kNumRoomTypes, 0);
  std::set<int32_t> rows;
  for (size_t i = 0; i < train.paths.size(); ++i) {
    for (int32_t n : train.paths[i]) rows.insert(w.rowOfNode[train.scanOfPath[i]][n]);
  }
  for (int32_t row : rows) {
    for (int32_t h = 0; h < knowledge::kNumHeadings; ++h) {
      const int8_t* m = w.data.maps.data() + (static_cast<int64_t>(row) * knowledge::kNumHeadings + h) * cells;
      const int8_t centre = m[cells / 2];
      if (centre < 0) continue;
      if (h == 0) ++centreCount[centre];
      for (int64_t c = 0; c < cells; ++c) {
        if (m[c] == knowledge::kCellUnknown) continue;
        ++known[c];
        same[c] += m[c] == centre;
        none[c] += m[c] == knowledge::kCellNone;
      }
    }
  }
  p.same.resize(cells);
  p.none.resize(cells);
  for (int64_t c = 0; c < cells; ++c) {
    p.same[c] = known[c] > 0 ? static_cast<double>(same[c]) / static_cast<double>(known[c]) : 0.0;
    p.none[c] = known[c] > 0 ? static_cast<double>(none[c]) / static_cast<double>(known[c]) : 0.0;
  }
  p.fallbackType = std::max_element(centreCount.begin(), centreCount.end()) - centreCount.begin();
  const auto adjacency =
      knowledge::adjacencyFromKnowledge(knowledge::buildFromLabels(root), knowledge::trainScans(root));
  const std::vector<double> cond = knowledge::conditionalMatrix(adjacency, knowledge::AdjacencyKind::kConnected);
  p.bestNeighbour.assign(kNumRoomTypes, -1);
  p.bestNeighbourP.assign(kNumRoomTypes, 0.0);
  for (int32_t r = 0; r < kNumRoomTypes; ++r) {
    double best = 0, rest = 0;
    for (int32_t j = 0; j < kNumRoomTypes; ++j) {
      const double v = cond[static_cast<size_t>(r) * kNumRoomTypes + j];
      if (j == r) continue;
      rest += v;
      if (v > best) {
        best = v;
        p.bestNeighbour[r] = j;
      }
    }
    p.bestNeighbourP[r] = rest > 0 ? best / rest : 0.0;  // among the other types
  }
  return p;
}

// Confusion counts of one method: all cells and hidden cells.

namespace {

struct Confusion {
  std::vector<int64_t> all = std::vector<int64_t>(kMapClasses * kMapClasses, 0);
  int64_t hiddenTotal = 0, hiddenCorrect = 0;
  void add(int64_t truth, int64_t pred, bool hidden) {
    ++all[truth * kMapClasses + pred];
    if (hidden) {
      ++hiddenTotal;
      hiddenCorrect += truth == pred;
    }
  }
  LocalityMetrics metrics() const {
    LocalityMetrics m;
    int64_t total = 0, correct = 0;
    double iouSum = 0;
    int32_t classes = 0;
    for (int64_t k = 0; k < kMapClasses; ++k) {
      int64_t tp = all[k * kMapClasses + k], rowSum = 0, colSum = 0;
      for (int64_t j = 0; j < kMapClasses; ++j) {
        rowSum += all[k * kMapClasses + j];
        colSum += all[j * kMapClasses + k];
      }
      total += rowSum;
      correct += tp;
      if (k < kNumRoomTypes && rowSum > 0) {
        iouSum += static_cast<double>(tp) / static_cast<double>(rowSum + colSum - tp);
        ++classes;
      }
    }
    m.cells = total;
    m.hiddenCells = hiddenTotal;
    m.accuracy = total > 0 ? static_cast<double>(correct) / static_cast<double>(total) : 0.0;
    m.hiddenAccuracy = hiddenTotal > 0 ? static_cast<double>(hiddenCorrect) / static_cast<double>(hiddenTotal) : 0.0;
    m.meanIoU = classes > 0 ? iouSum / classes : 0.0;
    return m;
  }
};


}  // namespace

LocalityEvalReport evaluatePredictor(models::LocalityPredictor& net, const LocalityWorld& w, const Prior& prior,
                            const std::vector<Trajectory>& trajectories, const std::string& splitName,
                            const std::vector<int32_t>& pathOf) {
  torch::NoGradGuard noGrad;
  net->eval();
  Confusion pred, pri, vis, priTrue;
  LocalityEvalReport report;
  report.split = splitName;
  report.trajectories = static_cast<int64_t>(trajectories.size());
  const int64_t cells = w.data.cells;
  const int32_t grid = w.table.config().grid, rings = grid / 2 + 1;
  std::vector<int32_t> ringOf(static_cast<size_t>(cells));
  for (int64_t c = 0; c < cells; ++c) ringOf[static_cast<size_t>(c)] = knowledge::cellRing(static_cast<int32_t>(c), grid);
  std::vector<Confusion> ringPred(rings), ringPri(rings), ringVis(rings);
  WINNAV_CHECK(pathOf.empty() || pathOf.size() == trajectories.size(), "evaluatePredictor: ", pathOf.size(),
               " path indices for ", trajectories.size(), " trajectories");
  if (!pathOf.empty()) report.byPath.resize(static_cast<size_t>(*std::max_element(pathOf.begin(), pathOf.end())) + 1);
  for (const auto& batch : trajectoryBatches(trajectories, 64, 0, false)) {
    models::LocalityState state = net->initialState(static_cast<int64_t>(batch.size()));
    for (size_t t = 0; t < longest(batch); ++t) {
      const StepBatch s = stepBatch(w.data, batch, t);
      const models::LocalityStep out = net->step(s.features, s.depth, s.heading, s.action, state);
      const torch::Tensor p = out.logits.argmax(2).contiguous();
      const torch::Tensor q = out.probeLogits.argmax(2).contiguous();
      const torch::Tensor visible = out.visible.contiguous();
      const int64_t* pp = p.data_ptr<int64_t>();
      const int64_t* qq = q.data_ptr<int64_t>();
      const bool* vv = visible.data_ptr<bool>();
      const int64_t* tg = s.target.data_ptr<int64_t>();
      const bool* rows = s.rowMask.data_ptr<bool>();
      const int64_t* centre = s.centreType.data_ptr<int64_t>();
      // The references' current room, as the agent perceives it: the probe's likeliest room
      // type (not none) at the centre cell, which every view with a depth sees.
      const torch::Tensor perceived =
          out.probeLogits.select(1, cells / 2).slice(1, 0, kNumRoomTypes).argmax(1).contiguous();
      const int64_t* room = perceived.data_ptr<int64_t>();
      for (int64_t i = 0; i < static_cast<int64_t>(batch.size()); ++i) {
        if (!rows[i]) continue;
        ++report.steps;
        LocalityPathScore* path =
            pathOf.empty() ? nullptr : &report.byPath[static_cast<size_t>(pathOf[static_cast<size_t>(batch[i] - trajectories.data())])];
        if (path) ++path->steps;
        for (int64_t c = 0; c < cells; ++c) {
          const int64_t truth = tg[i * cells + c];
          if (truth == kIgnore) continue;
          const bool seen = vv[i * cells + c];
          const int64_t predicted = pp[i * cells + c], fromPrior = prior.predict(room[i], c);
          if (path) {
            ++path->cells;
            path->correct += predicted == truth;
            path->hiddenCells += !seen;
            path->hiddenCorrect += !seen && predicted == truth;
          }
          const int64_t fromVisible = seen ? qq[i * cells + c] : room[i];
          pred.add(truth, predicted, !seen);
          pri.add(truth, fromPrior, !seen);
          vis.add(truth, fromVisible, !seen);
          priTrue.add(truth, prior.predict(centre[i], c), !seen);
          const int32_t ring = ringOf[static_cast<size_t>(c)];
          ringPred[ring].add(truth, predicted, !seen);
          ringPri[ring].add(truth, fromPrior, !seen);
          ringVis[ring].add(truth, fromVisible, !seen);
        }
      }
    }
  }
  report.predictor = pred.metrics();
  report.priorOnly = pri.metrics();
  report.visibleOnly = vis.metrics();
  report.priorTrueRoom = priTrue.metrics();
  for (int32_t r = 0; r < rings; ++r) {
    const int64_t ringCells = r == 0 ? 1 : 8 * r;  // the square of side 2r + 1 less the one inside it
    report.byRing.push_back(
        {r, report.steps * ringCells, ringPred[r].metrics(), ringPri[r].metrics(), ringVis[r].metrics()});
  }
  return report;
}


}  // namespace winnav::train::detail
