#include "winnav/train/LocalityTrainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numeric>
#include <set>

#include "RunFiles.h"
#include "Threads.h"
#include "winnav/core/Error.h"
#include "winnav/core/Rng.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/knowledge/Adjacency.h"
#include "winnav/knowledge/LabelKnowledge.h"
#include "winnav/knowledge/LocalityMapTable.h"
#include "winnav/models/LocalityPredictor.h"
#include "LocalityIo.h"

namespace winnav::train {
namespace fs = std::filesystem;

namespace {

constexpr int32_t kHorizonFirst = 12, kHorizonViews = 12;
constexpr int64_t kNoneClass = knowledge::kNumRoomTypes;  // class 30
constexpr int64_t kNumClasses = knowledge::kNumRoomTypes + 1;
constexpr int64_t kIgnore = -100;
constexpr double kStepRad = 2.0 * M_PI / kHorizonViews;

using detail::atomicTorchSave;
using detail::atomicWriteText;
using detail::Clock;
using detail::secondsSince;

int32_t headingIndex(double rad) {
  const double steps = std::round(rad / kStepRad);
  return static_cast<int32_t>(((static_cast<int64_t>(steps) % kHorizonViews) + kHorizonViews) % kHorizonViews);
}

// One step of a trajectory: the viewpoint (row of the gathered features), the agent's heading
// index and the previous move relative to the previous heading.
struct StepRef {
  int32_t row = 0;
  int8_t heading = 0;
  float relCos = 0, relSin = 0, start = 1;
};
using Trajectory = std::vector<StepRef>;

// Features, depths and ground-truth maps of every viewpoint of the split's scans, gathered
// into contiguous rows (row = viewpoint) so that batches are plain copies.
struct Gathered {
  int64_t dim = 0, cells = 0;
  std::vector<std::string> keys;
  std::vector<float> features;  // [rows, 12, dim]
  std::vector<float> depth;     // [rows, 12]
  std::vector<int8_t> maps;     // [rows, 12 headings, cells]
};

struct Split {
  std::vector<std::vector<int32_t>> paths;  // rows along each unique R2R path
  std::vector<int32_t> startHeading;        // R2R start heading index of each path
  std::vector<int32_t> scanOfPath;          // GraphSet index
};

struct World {
  io::DatasetPaths paths;
  graph::GraphSet graphs;
  std::unique_ptr<features::InMemoryStore> store;
  knowledge::LocalityMapTable table;
  Gathered data;
  // Rows of each graph node: rowOfNode[scan][node].
  std::vector<std::vector<int32_t>> rowOfNode;
};

fs::path modelFile(const fs::path& run, const std::string& name) { return run / (name + ".pt"); }


World loadWorld(const fs::path& root, const fs::path& featuresFile, int32_t grid, double cellM,
                const LocalityProgressFn& progress) {
  World w{io::DatasetPaths::open(root), {}, {}, {}, {}, {}};
  w.graphs = graph::GraphSet::load(w.paths);
  WINNAV_CHECK(fs::exists(featuresFile), featuresFile.string(),
               ": no such features file (build one with: winnav features build --data ", root.string(), ")");
  w.store = features::loadStore(featuresFile);
  knowledge::LocalityMapConfig mc;
  mc.grid = grid;
  mc.cellM = cellM;
  mc.validate();
  if (progress) progress("locality map ground truth " + std::to_string(grid) + "x" + std::to_string(grid) + "...");
  w.table = knowledge::LocalityMapTable::build(root, mc);
  Gathered& d = w.data;
  d.dim = w.store->dim();
  d.cells = static_cast<int64_t>(grid) * grid;
  w.rowOfNode.resize(w.graphs.numScans());
  int64_t withDepth = 0, missing = 0;
  std::string firstMissing;
  for (int32_t s = 0; s < w.graphs.numScans(); ++s) {
    const graph::NavGraph& g = w.graphs.graph(s);
    w.rowOfNode[s].assign(g.numNodes(), -1);
    for (int32_t v = 0; v < g.numNodes(); ++v) {
      const std::string key = features::featureKey(g.scan(), g.viewpointId(v));
      if (!w.store->contains(key) || !w.table.contains(key)) {
        if (firstMissing.empty()) firstMissing = key;
        ++missing;
        continue;
      }
      const int32_t row = static_cast<int32_t>(d.keys.size());
      w.rowOfNode[s][v] = row;
      d.keys.push_back(key);
      const float* f = w.store->features(key);
      d.features.insert(d.features.end(), f + kHorizonFirst * d.dim, f + (kHorizonFirst + kHorizonViews) * d.dim);
      const float* dep = w.store->depthM(key);
      if (dep != nullptr) {
        d.depth.insert(d.depth.end(), dep + kHorizonFirst, dep + kHorizonFirst + kHorizonViews);
        ++withDepth;
      } else {
        d.depth.insert(d.depth.end(), kHorizonViews, 0.0f);
      }
      for (int32_t h = 0; h < knowledge::kNumHeadings; ++h) {
        const int8_t* m = w.table.map(key, h);
        d.maps.insert(d.maps.end(), m, m + d.cells);
      }
    }
  }
  WINNAV_CHECK(!d.keys.empty(), featuresFile.string(), ": holds none of the viewpoints of ", root.string());
  WINNAV_CHECK(withDepth > 0, featuresFile.string(),
               ": has no depth summaries (group /depth); the egocentric mapper needs them");
  if (missing > 0 && progress) {
    progress("note: " + std::to_string(missing) + " viewpoints lack features or a map (first: " + firstMissing +
             "); trajectories through them are cut there");
  }
  return w;
}

Split loadSplit(const World& w, const std::string& split, int32_t maxPaths) {
  Split out;
  std::set<std::pair<std::string, std::vector<std::string>>> seen;
  for (const io::EpisodeRecord& e : io::loadR2R(w.paths.episodes(io::Task::kR2R, split))) {
    if (e.path.size() < 2 || !seen.insert({e.scan, e.path}).second) continue;
    const auto scan = w.graphs.find(e.scan);
    if (!scan) continue;
    const graph::NavGraph& g = w.graphs.graph(*scan);
    std::vector<int32_t> nodes;
    for (const std::string& vp : e.path) {
      const auto n = g.find(vp);
      if (!n || w.rowOfNode[*scan][*n] < 0) break;
      nodes.push_back(*n);
    }
    if (nodes.size() < 2) continue;
    out.paths.push_back(nodes);
    out.startHeading.push_back(headingIndex(e.headingRad));
    out.scanOfPath.push_back(*scan);
    if (maxPaths > 0 && static_cast<int32_t>(out.paths.size()) >= maxPaths) break;
  }
  WINNAV_CHECK(!out.paths.empty(), w.paths.episodes(io::Task::kR2R, split).string(),
               ": no usable R2R paths (with features and maps)");
  return out;
}

// Steps along `nodes` (graph nodes of one scan) from start heading index h0.
Trajectory walk(const World& w, int32_t scan, const std::vector<int32_t>& nodes, int32_t h0) {
  const graph::NavGraph& g = w.graphs.graph(scan);
  Trajectory t;
  int32_t heading = h0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    StepRef s;
    s.row = w.rowOfNode[scan][nodes[i]];
    if (s.row < 0) break;
    if (i > 0) {
      const graph::Vec3& a = g.position(nodes[i - 1]);
      const graph::Vec3& b = g.position(nodes[i]);
      const double move = std::atan2(b.x - a.x, b.y - a.y);
      const double rel = move - heading * kStepRad;
      s.relCos = static_cast<float>(std::cos(rel));
      s.relSin = static_cast<float>(std::sin(rel));
      s.start = 0;
      heading = headingIndex(move);
    }
    s.heading = static_cast<int8_t>(heading);
    t.push_back(s);
  }
  return t;
}

// A perturbed copy of a path: at each step, with probability p, a random neighbour instead of
// the path's next node, then the shortest way on to the goal (at most path length + 4 steps).
std::vector<int32_t> perturb(const graph::NavGraph& g, const std::vector<int32_t>& path, double p, Rng& rng) {
  const int32_t goal = path.back();
  std::vector<int32_t> out{path.front()};
  size_t onPath = 0;  // index into `path` while still on it
  bool left = false;
  const size_t maxSteps = path.size() + 4;
  while (out.back() != goal && out.size() < maxSteps) {
    const int32_t here = out.back();
    int32_t next;
    const auto nbrs = g.neighbours(here);
    if (rng.uniform() < p && nbrs.size() > 0) {
      next = nbrs[static_cast<size_t>(rng.uniformInt(0, static_cast<int64_t>(nbrs.size()) - 1))];
      left = true;
    } else if (!left && onPath + 1 < path.size()) {
      next = path[onPath + 1];
    } else {
      next = g.nextHop(here, goal);
      if (next < 0) break;
    }
    if (!left) ++onPath;
    out.push_back(next);
  }
  return out;
}

std::vector<Trajectory> makeTrajectories(const World& w, const Split& split, int32_t headings, double perturbP,
                                         uint64_t seed, bool train) {
  std::vector<Trajectory> out;
  for (size_t p = 0; p < split.paths.size(); ++p) {
    Rng rng = Rng::forItem(seed, p);
    const int32_t scan = split.scanOfPath[p];
    for (int32_t k = 0; k < headings; ++k) {
      const int32_t h0 = k == 0 ? split.startHeading[p] : static_cast<int32_t>(rng.uniformInt(0, kHorizonViews - 1));
      out.push_back(walk(w, scan, split.paths[p], h0));
      if (train && perturbP > 0) {
        out.push_back(walk(w, scan, perturb(w.graphs.graph(scan), split.paths[p], perturbP, rng), h0));
      }
    }
  }
  out.erase(std::remove_if(out.begin(), out.end(), [](const Trajectory& t) { return t.empty(); }), out.end());
  return out;
}

// Tensors of step t of a batch of trajectories (rows past a trajectory's end are padding).
struct StepBatch {
  torch::Tensor features, depth, heading, action, target, rowMask, centreType;
};

StepBatch stepBatch(const Gathered& d, const std::vector<const Trajectory*>& batch, size_t t) {
  const int64_t b = static_cast<int64_t>(batch.size());
  StepBatch s;
  s.features = torch::zeros({b, kHorizonViews, d.dim});
  s.depth = torch::zeros({b, kHorizonViews});
  s.heading = torch::zeros({b});
  s.action = torch::zeros({b, 3});
  s.target = torch::full({b, d.cells}, kIgnore, torch::kInt64);
  s.rowMask = torch::zeros({b}, torch::kBool);
  s.centreType = torch::full({b}, kIgnore, torch::kInt64);
  float* f = s.features.data_ptr<float>();
  float* dep = s.depth.data_ptr<float>();
  float* head = s.heading.data_ptr<float>();
  float* act = s.action.data_ptr<float>();
  int64_t* tgt = s.target.data_ptr<int64_t>();
  bool* mask = s.rowMask.data_ptr<bool>();
  int64_t* centre = s.centreType.data_ptr<int64_t>();
  const int64_t rowFloats = kHorizonViews * d.dim;
  for (int64_t i = 0; i < b; ++i) {
    const Trajectory& tr = *batch[i];
    if (t >= tr.size()) continue;
    const StepRef& st = tr[t];
    std::copy_n(d.features.data() + st.row * rowFloats, rowFloats, f + i * rowFloats);
    std::copy_n(d.depth.data() + st.row * kHorizonViews, kHorizonViews, dep + i * kHorizonViews);
    head[i] = static_cast<float>(st.heading * kStepRad);
    act[i * 3] = st.relCos;
    act[i * 3 + 1] = st.relSin;
    act[i * 3 + 2] = st.start;
    mask[i] = true;
    const int8_t* m = d.maps.data() + (static_cast<int64_t>(st.row) * knowledge::kNumHeadings + st.heading) * d.cells;
    for (int64_t c = 0; c < d.cells; ++c) {
      tgt[i * d.cells + c] = m[c] == knowledge::kCellUnknown ? kIgnore : m[c] == knowledge::kCellNone ? kNoneClass : m[c];
    }
    centre[i] = tgt[i * d.cells + d.cells / 2];
  }
  return s;
}

// Prior-only reference: per cell, how often the train maps hold the centre's own type, none,
// or another type, and the connected-adjacency neighbour type likeliest for each room type.
struct Prior {
  std::vector<double> same, none;          // [cells]
  std::vector<int64_t> bestNeighbour;      // [30] type index, or −1
  std::vector<double> bestNeighbourP;      // [30]
  int64_t fallbackType = 0;                // most frequent centre type
  int64_t predict(int64_t centreType, int64_t cell) const {
    const int64_t r = centreType >= 0 && centreType < knowledge::kNumRoomTypes ? centreType : fallbackType;
    const double other = (1.0 - same[cell] - none[cell]) * bestNeighbourP[r];
    if (same[cell] >= none[cell] && same[cell] >= other) return r;
    if (none[cell] >= other) return kNoneClass;
    return bestNeighbour[r] >= 0 ? bestNeighbour[r] : r;
  }
};

Prior buildPrior(const fs::path& root, const World& w, const Split& train) {
  Prior p;
  const int64_t cells = w.data.cells;
  std::vector<int64_t> same(cells, 0), none(cells, 0), known(cells, 0), centreCount(knowledge::kNumRoomTypes, 0);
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
  p.bestNeighbour.assign(knowledge::kNumRoomTypes, -1);
  p.bestNeighbourP.assign(knowledge::kNumRoomTypes, 0.0);
  for (int32_t r = 0; r < knowledge::kNumRoomTypes; ++r) {
    double best = 0, rest = 0;
    for (int32_t j = 0; j < knowledge::kNumRoomTypes; ++j) {
      const double v = cond[static_cast<size_t>(r) * knowledge::kNumRoomTypes + j];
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
struct Confusion {
  std::vector<int64_t> all = std::vector<int64_t>(kNumClasses * kNumClasses, 0);
  int64_t hiddenTotal = 0, hiddenCorrect = 0;
  void add(int64_t truth, int64_t pred, bool hidden) {
    ++all[truth * kNumClasses + pred];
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
    for (int64_t k = 0; k < kNumClasses; ++k) {
      int64_t tp = all[k * kNumClasses + k], rowSum = 0, colSum = 0;
      for (int64_t j = 0; j < kNumClasses; ++j) {
        rowSum += all[k * kNumClasses + j];
        colSum += all[j * kNumClasses + k];
      }
      total += rowSum;
      correct += tp;
      if (k < knowledge::kNumRoomTypes && rowSum > 0) {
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

models::LocalityPredictorOptions predictorOptions(const LocalityTrainConfig& c, int64_t dim) {
  models::LocalityPredictorOptions o;
  o.grid = c.grid;
  o.cellM = c.cellM;
  o.featureDim = dim;
  o.mapChannels = c.mapChannels;
  o.decoderDim = c.decoderDim;
  o.hiddenDim = c.hiddenDim;
  o.actionDim = c.actionDim;
  o.numClasses = kNumClasses;
  o.dropout = c.dropout;
  return o;
}

// Batches of trajectories in a seeded order.
std::vector<std::vector<const Trajectory*>> batches(const std::vector<Trajectory>& all, int32_t size, uint64_t seed,
                                                    bool shuffle) {
  std::vector<size_t> order(all.size());
  std::iota(order.begin(), order.end(), 0);
  if (shuffle) {
    Rng rng(seed);
    std::shuffle(order.begin(), order.end(), rng.engine());
  }
  std::vector<std::vector<const Trajectory*>> out;
  for (size_t i = 0; i < order.size(); i += static_cast<size_t>(size)) {
    std::vector<const Trajectory*> b;
    for (size_t j = i; j < std::min(order.size(), i + size); ++j) b.push_back(&all[order[j]]);
    out.push_back(std::move(b));
  }
  return out;
}

size_t longest(const std::vector<const Trajectory*>& batch) {
  size_t t = 0;
  for (const Trajectory* tr : batch) t = std::max(t, tr->size());
  return t;
}

LocalityEvalReport evaluate(models::LocalityPredictor& net, const World& w, const Prior& prior,
                            const std::vector<Trajectory>& trajectories, const std::string& splitName) {
  torch::NoGradGuard noGrad;
  net->eval();
  Confusion pred, pri, vis, priTrue;
  LocalityEvalReport report;
  report.split = splitName;
  report.trajectories = static_cast<int64_t>(trajectories.size());
  const int64_t cells = w.data.cells;
  for (const auto& batch : batches(trajectories, 64, 0, false)) {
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
          out.probeLogits.select(1, cells / 2).slice(1, 0, knowledge::kNumRoomTypes).argmax(1).contiguous();
      const int64_t* room = perceived.data_ptr<int64_t>();
      for (int64_t i = 0; i < static_cast<int64_t>(batch.size()); ++i) {
        if (!rows[i]) continue;
        ++report.steps;
        for (int64_t c = 0; c < cells; ++c) {
          const int64_t truth = tg[i * cells + c];
          if (truth == kIgnore) continue;
          const bool seen = vv[i * cells + c];
          pred.add(truth, pp[i * cells + c], !seen);
          pri.add(truth, prior.predict(room[i], c), !seen);
          vis.add(truth, seen ? qq[i * cells + c] : room[i], !seen);
          priTrue.add(truth, prior.predict(centre[i], c), !seen);
        }
      }
    }
  }
  report.predictor = pred.metrics();
  report.priorOnly = pri.metrics();
  report.visibleOnly = vis.metrics();
  report.priorTrueRoom = priTrue.metrics();
  return report;
}

io::Json metricsJson(const LocalityMetrics& m) {
  return io::Json{{"accuracy", m.accuracy}, {"hidden_accuracy", m.hiddenAccuracy}, {"miou", m.meanIoU},
                  {"cells", m.cells}, {"hidden_cells", m.hiddenCells}};
}

struct RunFiles {
  LocalityTrainConfig config;
  fs::path features;
  int64_t dim = 0;
};

RunFiles readRun(const fs::path& runDir) {
  const fs::path file = runDir / "config.json";
  WINNAV_CHECK(fs::exists(file), file.string(), ": missing (train a predictor with: winnav locality train)");
  const io::Json j = io::readJsonFile(file);
  const io::JsonWhere where(file.string());
  RunFiles r;
  r.config = LocalityTrainConfig::fromJson(io::requireField(j, "train", where), file.string());
  r.features = io::asString(io::requireField(j, "features", where), where.field("features"));
  r.dim = io::asInt(io::requireField(j, "feature_dim", where), where.field("feature_dim"));
  return r;
}

models::LocalityPredictor loadBest(const fs::path& runDir, const RunFiles& run) {
  models::LocalityPredictor net(predictorOptions(run.config, run.dim));
  const fs::path best = modelFile(runDir, "best");
  WINNAV_CHECK(fs::exists(best), best.string(), ": missing (the run has not finished an epoch)");
  try {
    torch::load(net, best.string());
  } catch (const c10::Error& e) {
    throw Error(best.string() + ": cannot load the model: " + e.what_without_backtrace());
  }
  net->eval();
  return net;
}

}  // namespace

detail::FrozenPredictor detail::loadFrozenPredictor(const fs::path& runDir) {
  const RunFiles run = readRun(runDir);
  FrozenPredictor p;
  p.net = loadBest(runDir, run);
  for (auto& param : p.net->parameters()) param.set_requires_grad(false);
  p.grid = run.config.grid;
  p.cellM = run.config.cellM;
  p.featureDim = run.dim;
  p.features = run.features;
  return p;
}

void LocalityTrainConfig::validate() const {
  WINNAV_CHECK(grid >= 1 && grid <= 63 && grid % 2 == 1, "locality train: grid must be odd in 1..63, got ", grid);
  WINNAV_CHECK(std::isfinite(cellM) && cellM > 0 && cellM <= 10, "locality train: cell must be in (0, 10] m, got ",
               cellM);
  WINNAV_CHECK(epochs >= 1, "locality train: epochs must be >= 1, got ", epochs);
  WINNAV_CHECK(batchSize >= 1, "locality train: batchSize must be >= 1, got ", batchSize);
  WINNAV_CHECK(lr > 0 && std::isfinite(lr), "locality train: lr must be > 0, got ", lr);
  WINNAV_CHECK(weightDecay >= 0, "locality train: weightDecay must be >= 0, got ", weightDecay);
  WINNAV_CHECK(gradClip > 0, "locality train: gradClip must be > 0, got ", gradClip);
  WINNAV_CHECK(headingsPerPath >= 1 && headingsPerPath <= 12, "locality train: headingsPerPath must be in 1..12, got ",
               headingsPerPath);
  WINNAV_CHECK(perturbProb >= 0 && perturbProb <= 1, "locality train: perturbProb must be in [0, 1], got ",
               perturbProb);
  WINNAV_CHECK(patience >= 1, "locality train: patience must be >= 1, got ", patience);
  WINNAV_CHECK(maxTrainPaths >= 0 && maxEvalPaths >= 0, "locality train: maxTrainPaths/maxEvalPaths must be >= 0");
  WINNAV_CHECK(threads >= 1, "locality train: threads must be >= 1, got ", threads);
  models::LocalityPredictorOptions o;
  o.grid = grid;
  o.cellM = cellM;
  o.mapChannels = mapChannels;
  o.decoderDim = decoderDim;
  o.hiddenDim = hiddenDim;
  o.actionDim = actionDim;
  o.dropout = dropout;
  o.validate();
}

io::Json LocalityTrainConfig::toJson() const {
  return io::Json{{"grid", grid},
                  {"cellM", cellM},
                  {"epochs", epochs},
                  {"batchSize", batchSize},
                  {"lr", lr},
                  {"weightDecay", weightDecay},
                  {"gradClip", gradClip},
                  {"headingsPerPath", headingsPerPath},
                  {"perturbProb", perturbProb},
                  {"patience", patience},
                  {"mapChannels", mapChannels},
                  {"decoderDim", decoderDim},
                  {"hiddenDim", hiddenDim},
                  {"actionDim", actionDim},
                  {"dropout", dropout},
                  {"maxTrainPaths", maxTrainPaths},
                  {"maxEvalPaths", maxEvalPaths},
                  {"seed", seed},
                  {"threads", threads}};
}

LocalityTrainConfig LocalityTrainConfig::fromJson(const io::Json& j, const std::string& file) {
  const io::JsonWhere where(file + ": train");
  io::asObject(j, where);
  LocalityTrainConfig c;
  auto integer = [&](const char* k) { return io::asInt(io::requireField(j, k, where), where.field(k)); };
  auto number = [&](const char* k) { return io::asFiniteNumber(io::requireField(j, k, where), where.field(k)); };
  c.grid = static_cast<int32_t>(integer("grid"));
  c.cellM = number("cellM");
  c.epochs = static_cast<int32_t>(integer("epochs"));
  c.batchSize = static_cast<int32_t>(integer("batchSize"));
  c.lr = number("lr");
  c.weightDecay = number("weightDecay");
  c.gradClip = number("gradClip");
  c.headingsPerPath = static_cast<int32_t>(integer("headingsPerPath"));
  c.perturbProb = number("perturbProb");
  c.patience = static_cast<int32_t>(integer("patience"));
  c.mapChannels = integer("mapChannels");
  c.decoderDim = integer("decoderDim");
  c.hiddenDim = integer("hiddenDim");
  c.actionDim = integer("actionDim");
  c.dropout = number("dropout");
  c.maxTrainPaths = static_cast<int32_t>(integer("maxTrainPaths"));
  c.maxEvalPaths = static_cast<int32_t>(integer("maxEvalPaths"));
  c.seed = static_cast<uint64_t>(integer("seed"));
  c.threads = static_cast<int32_t>(integer("threads"));
  try {
    c.validate();
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
  return c;
}

io::Json LocalityEvalReport::toJson() const {
  return io::Json{{"split", split},
                  {"trajectories", trajectories},
                  {"steps", steps},
                  {"predictor", metricsJson(predictor)},
                  {"prior_only", metricsJson(priorOnly)},
                  {"visible_only", metricsJson(visibleOnly)},
                  {"prior_only_true_room", metricsJson(priorTrueRoom)}};
}

LocalityEvalReport trainLocalityPredictor(const fs::path& root, const fs::path& featuresFile, const fs::path& runDir,
                                          const LocalityTrainConfig& requested, bool resume,
                                          const LocalityProgressFn& progress) {
  LocalityTrainConfig config = requested;
  fs::path features = featuresFile;
  int32_t firstEpoch = 1;
  double bestIoU = -1;
  int32_t badEpochs = 0;
  if (resume) {
    const RunFiles run = readRun(runDir);
    config = run.config;
    config.epochs = std::max(run.config.epochs, requested.epochs);  // a resume may extend the run
    if (features.empty()) features = run.features;
    const io::Json last = io::readJsonFile(runDir / "last.json");
    const io::JsonWhere where((runDir / "last.json").string());
    firstEpoch = static_cast<int32_t>(io::asInt(io::requireField(last, "epoch", where), where.field("epoch"))) + 1;
    bestIoU = io::asFiniteNumber(io::requireField(last, "best_miou", where), where.field("best_miou"));
    badEpochs = static_cast<int32_t>(io::asInt(io::requireField(last, "bad_epochs", where), where.field("bad_epochs")));
  }
  config.validate();
  detail::setThreads(config.threads);
  World w = loadWorld(root, features, config.grid, config.cellM, progress);
  const Split train = loadSplit(w, "train", config.maxTrainPaths);
  const Split val = loadSplit(w, "val_unseen", config.maxEvalPaths);
  const Prior prior = buildPrior(root, w, train);
  const std::vector<Trajectory> valTrajectories = makeTrajectories(w, val, 2, 0.0, config.seed + 7919, false);

  fs::create_directories(runDir);
  torch::manual_seed(config.seed);  // the initial weights (a resume overwrites them)
  models::LocalityPredictor net(predictorOptions(config, w.data.dim));
  torch::optim::AdamW optimizer(net->parameters(),
                                torch::optim::AdamWOptions(config.lr).weight_decay(config.weightDecay));
  if (resume) {
    torch::load(net, modelFile(runDir, "last").string());
    torch::load(optimizer, (runDir / "last.optim.pt").string());
  } else {
    io::Json j{{"train", config.toJson()},
               {"features", fs::absolute(features).string()},
               {"feature_dim", w.data.dim},
               {"data", fs::absolute(root).string()}};
    atomicWriteText(runDir / "config.json", j.dump(1) + "\n");
    std::ofstream(runDir / "log.jsonl", std::ios::trunc);
  }
  if (progress) {
    progress("locality predictor: " + std::to_string(train.paths.size()) + " train paths, " +
             std::to_string(val.paths.size()) + " val_unseen paths, " + std::to_string(w.data.keys.size()) +
             " viewpoints, features D=" + std::to_string(w.data.dim) + ", grid " + std::to_string(config.grid) +
             " x " + std::to_string(config.cellM) + " m");
  }
  LocalityEvalReport best;
  if (resume && fs::exists(modelFile(runDir, "best"))) {
    models::LocalityPredictor bestNet(predictorOptions(config, w.data.dim));
    torch::load(bestNet, modelFile(runDir, "best").string());
    best = evaluate(bestNet, w, prior, valTrajectories, "val_unseen");
  }
  for (int32_t epoch = firstEpoch; epoch <= config.epochs && badEpochs < config.patience; ++epoch) {
    const auto t0 = Clock::now();
    torch::manual_seed(config.seed * 1000003ull + static_cast<uint64_t>(epoch));
    const std::vector<Trajectory> trajectories =
        makeTrajectories(w, train, config.headingsPerPath, config.perturbProb, config.seed * 31 + epoch, true);
    const auto list = batches(trajectories, config.batchSize, config.seed * 17 + epoch, true);
    net->train();
    double lossSum = 0;
    double lossSteps = 0;
    for (size_t bi = 0; bi < list.size(); ++bi) {
      const auto& batch = list[bi];
      models::LocalityState state = net->initialState(static_cast<int64_t>(batch.size()));
      torch::Tensor loss = torch::zeros({});
      int64_t steps = 0;
      for (size_t t = 0; t < longest(batch); ++t) {
        const StepBatch s = stepBatch(w.data, batch, t);
        const models::LocalityStep out = net->step(s.features, s.depth, s.heading, s.action, state);
        loss = loss + models::localityLoss(out.logits, s.target, s.rowMask);
        // The probe learns from visible cells only.
        const torch::Tensor visibleTarget = torch::where(out.visible, s.target, torch::full_like(s.target, kIgnore));
        loss = loss + models::localityLoss(out.probeLogits, visibleTarget, s.rowMask);
        ++steps;
      }
      loss = loss / static_cast<double>(steps);
      optimizer.zero_grad();
      loss.backward();
      torch::nn::utils::clip_grad_norm_(net->parameters(), config.gradClip);
      optimizer.step();
      lossSum += loss.item<double>();
      ++lossSteps;
      if (progress && (bi + 1) % std::max<size_t>(1, list.size() / 10) == 0) {
        const int filled = static_cast<int>(20 * (bi + 1) / list.size());
        progress("epoch " + std::to_string(epoch) + "/" + std::to_string(config.epochs) + " [" +
                 std::string(static_cast<size_t>(filled), '#') + std::string(static_cast<size_t>(20 - filled), '-') +
                 "] loss " + std::to_string(lossSum / lossSteps).substr(0, 6));
      }
    }
    const LocalityEvalReport report = evaluate(net, w, prior, valTrajectories, "val_unseen");
    const bool better = report.predictor.meanIoU > bestIoU;
    if (better) {
      bestIoU = report.predictor.meanIoU;
      badEpochs = 0;
      best = report;
      atomicTorchSave(net, modelFile(runDir, "best"));
    } else {
      ++badEpochs;
    }
    atomicTorchSave(net, modelFile(runDir, "last"));
    atomicTorchSave(optimizer, runDir / "last.optim.pt");
    atomicWriteText(runDir / "last.json",
                    io::Json{{"epoch", epoch}, {"best_miou", bestIoU}, {"bad_epochs", badEpochs}}.dump() + "\n");
    const double seconds = secondsSince(t0);
    {
      io::Json line{{"epoch", epoch},
                    {"train_loss", lossSum / std::max(1.0, lossSteps)},
                    {"seconds", seconds},
                    {"val_unseen", report.toJson()},
                    {"best", better}};
      std::ofstream log(runDir / "log.jsonl", std::ios::app);
      log << line.dump() << '\n';
    }
    if (progress) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "epoch %d: loss %.3f, val_unseen acc %.3f hidden %.3f mIoU %.3f (prior %.3f, visible %.3f)%s, "
                    "%.1f s",
                    epoch, lossSum / std::max(1.0, lossSteps), report.predictor.accuracy,
                    report.predictor.hiddenAccuracy, report.predictor.meanIoU, report.priorOnly.meanIoU,
                    report.visibleOnly.meanIoU, better ? " *" : "", seconds);
      progress(buf);
    }
  }
  return best;
}

LocalityEvalReport evaluateLocalityPredictor(const fs::path& root, const fs::path& runDir, const std::string& split,
                                             const fs::path& featuresOverride) {
  const RunFiles run = readRun(runDir);
  detail::setThreads(run.config.threads);
  World w = loadWorld(root, featuresOverride.empty() ? run.features : featuresOverride, run.config.grid,
                      run.config.cellM, {});
  WINNAV_CHECK(w.data.dim == run.dim, "features D=", w.data.dim, " but the run was trained on D=", run.dim);
  const Split train = loadSplit(w, "train", run.config.maxTrainPaths);
  const Split s = loadSplit(w, split, run.config.maxEvalPaths);
  const Prior prior = buildPrior(root, w, train);
  models::LocalityPredictor net = loadBest(runDir, run);
  return evaluate(net, w, prior, makeTrajectories(w, s, 2, 0.0, run.config.seed + 7919, false), split);
}

void showLocalityPrediction(const fs::path& root, const fs::path& runDir, const std::string& scan,
                            const std::string& viewpoint, double headingRad, const fs::path& png,
                            const fs::path& featuresOverride) {
  const RunFiles run = readRun(runDir);
  const fs::path featuresFile = featuresOverride.empty() ? run.features : featuresOverride;
  const auto store = features::loadStore(featuresFile);
  const std::string key = features::featureKey(scan, viewpoint);
  WINNAV_CHECK(store->contains(key), featuresFile.string(), ": no features for scan '", scan, "' viewpoint '",
               viewpoint, "'");
  WINNAV_CHECK(store->dim() == run.dim, featuresFile.string(), ": D=", store->dim(), " but the run used D=", run.dim);
  models::LocalityPredictor net = loadBest(runDir, run);
  torch::NoGradGuard noGrad;
  const int32_t h = headingIndex(headingRad);
  torch::Tensor f = torch::from_blob(const_cast<float*>(store->features(key)) + kHorizonFirst * run.dim,
                                     {1, kHorizonViews, run.dim})
                        .clone();
  torch::Tensor d = torch::zeros({1, kHorizonViews});
  if (const float* dep = store->depthM(key)) {
    std::copy_n(dep + kHorizonFirst, kHorizonViews, d.data_ptr<float>());
  }
  models::LocalityState state = net->initialState(1);
  const models::LocalityStep out =
      net->step(f, d, torch::full({1}, static_cast<float>(h * kStepRad)), torch::tensor({{0.f, 0.f, 1.f}}), state);
  const torch::Tensor p = out.logits.argmax(2).contiguous();
  const int64_t cells = static_cast<int64_t>(run.config.grid) * run.config.grid;
  std::vector<int8_t> predicted(cells);
  for (int64_t c = 0; c < cells; ++c) {
    const int64_t k = p.data_ptr<int64_t>()[c];
    predicted[c] = k == kNoneClass ? knowledge::kCellNone : static_cast<int8_t>(k);
  }
  knowledge::LocalityMapConfig mc;
  mc.grid = run.config.grid;
  mc.cellM = run.config.cellM;
  const knowledge::LocalityMapTable table = knowledge::LocalityMapTable::build(root, mc, {}, {scan});
  WINNAV_CHECK(table.contains(key), root.string(), ": no locality map for ", key);
  const int8_t* gt = table.map(key, h);
  const fs::path gtPng = png.string() + ".truth.png";
  const std::string where = scan + " / " + viewpoint.substr(0, 8) + " heading " + std::to_string(h * 30) + " deg";
  knowledge::drawLocalityMap(std::vector<int8_t>(gt, gt + cells), mc, "ground truth: " + where, gtPng);
  knowledge::drawLocalityMap(predicted, mc, "predicted (first step): " + where, png, gtPng);
  std::error_code ec;
  fs::remove(gtPng, ec);
}

LocalityBench benchLocalityPredictor(int32_t grid, int64_t featureDim, int32_t threads) {
  detail::setThreads(threads);
  torch::manual_seed(0);
  LocalityTrainConfig c;
  c.grid = grid;
  models::LocalityPredictor net(predictorOptions(c, featureDim));
  net->eval();
  torch::NoGradGuard noGrad;
  LocalityBench out;
  for (const auto& p : net->parameters()) out.parameters += p.numel();
  auto run = [&](int64_t b, int32_t steps) {
    const torch::Tensor f = torch::rand({b, kHorizonViews, featureDim});
    const torch::Tensor d = torch::rand({b, kHorizonViews}) * 4;
    const torch::Tensor h = torch::rand({b}) * 6.28;
    const torch::Tensor a = torch::zeros({b, 3});
    models::LocalityState state = net->initialState(b);
    for (int32_t i = 0; i < 5; ++i) net->step(f, d, h, a, state);  // warm-up
    const auto t0 = Clock::now();
    for (int32_t i = 0; i < steps; ++i) net->step(f, d, h, a, state);
    return secondsSince(t0) / steps;
  };
  const double one = run(1, 300);
  const double many = run(32, 100);
  out.batch1Ms = 1000.0 * one;
  out.batch1StepsPerS = 1.0 / one;
  out.batch32StepsPerS = 32.0 / many;
  return out;
}

}  // namespace winnav::train
