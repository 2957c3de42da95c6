#include "LocalityData.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "winnav/core/Error.h"
#include "winnav/core/ViewGrid.h"
#include "winnav/io/Episodes.h"

namespace winnav::train::detail {
namespace fs = std::filesystem;

knowledge::LocalityMapConfig mapConfigOf(const LocalityTrainConfig& config) {
  knowledge::LocalityMapConfig mc;
  mc.grid = config.grid;
  mc.cellM = config.cellM;
  mc.labels = config.labels;
  mc.validate();
  return mc;
}

LocalityWorld loadLocalityWorld(const fs::path& root, const fs::path& featuresFile,
                                const knowledge::LocalityMapConfig& mc, const LocalityProgressFn& progress) {
  LocalityWorld w{io::DatasetPaths::open(root), {}, {}, {}, {}, {}};
  w.graphs = graph::GraphSet::load(w.paths);
  WINNAV_CHECK(fs::exists(featuresFile), featuresFile.string(),
               ": no such features file (build one with: winnav features build --data ", root.string(), ")");
  w.store = features::loadStore(featuresFile);
  features::requireDepth(features::keysWithDepth(*w.store), featuresFile.string());  // before any work
  mc.validate();
  const int32_t grid = mc.grid;
  if (progress) {
    progress("locality map ground truth " + std::to_string(grid) + "x" + std::to_string(grid) + " (labelled graphs: " +
             enumName(mc.labels) + ")...");
  }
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
      d.features.insert(d.features.end(), f + kHorizonFirstView * d.dim, f + (kHorizonFirstView + kHeadingCount) * d.dim);
      const float* dep = w.store->depthM(key);
      if (dep != nullptr) {
        d.depth.insert(d.depth.end(), dep + kHorizonFirstView, dep + kHorizonFirstView + kHeadingCount);
        ++withDepth;
      } else {
        d.depth.insert(d.depth.end(), kHeadingCount, 0.0f);
      }
      for (int32_t h = 0; h < knowledge::kNumHeadings; ++h) {
        const int8_t* m = w.table.map(key, h);
        d.maps.insert(d.maps.end(), m, m + d.cells);
      }
    }
  }
  WINNAV_CHECK(!d.keys.empty(), featuresFile.string(), ": holds none of the viewpoints of ", root.string());
  features::requireDepth(static_cast<size_t>(withDepth), featuresFile.string());
  if (missing > 0 && progress) {
    progress("note: " + std::to_string(missing) + " viewpoints lack features or a map (first: " + firstMissing +
             "); trajectories through them are cut there");
  }
  return w;
}


PathSplit loadPathSplit(const LocalityWorld& w, const std::string& split, int32_t maxPaths) {
  PathSplit out;
  std::map<std::pair<std::string, std::vector<std::string>>, int32_t> seen;  // path -> index, -1: unusable
  for (const io::EpisodeRecord& e : io::loadR2R(w.paths.episodes(io::Task::kR2R, split))) {
    if (e.path.size() < 2) continue;
    const auto [it, fresh] = seen.emplace(std::pair{e.scan, e.path}, -1);
    if (!fresh) {
      if (it->second >= 0) out.ids[static_cast<size_t>(it->second)].push_back(e.id);
      continue;
    }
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
    out.startHeading.push_back(headingStep(e.headingRad));
    out.scanOfPath.push_back(*scan);
    out.ids.push_back({e.id});
    it->second = static_cast<int32_t>(out.paths.size()) - 1;
    if (maxPaths > 0 && static_cast<int32_t>(out.paths.size()) >= maxPaths) break;
  }
  WINNAV_CHECK(!out.paths.empty(), w.paths.episodes(io::Task::kR2R, split).string(),
               ": no usable R2R paths (with features and maps)");
  return out;
}

// Steps along `nodes` (graph nodes of one scan) from start heading index h0.

Trajectory walk(const LocalityWorld& w, int32_t scan, const std::vector<int32_t>& nodes, int32_t h0) {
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
      const double rel = move - heading * kViewIncrementRad;
      s.relCos = static_cast<float>(std::cos(rel));
      s.relSin = static_cast<float>(std::sin(rel));
      s.start = 0;
      heading = headingStep(move);
    }
    s.heading = static_cast<int8_t>(heading);
    t.push_back(s);
  }
  return t;
}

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

std::vector<Trajectory> makeTrajectories(const LocalityWorld& w, const PathSplit& split, int32_t headings, double perturbP,
                                         uint64_t seed, bool train, std::vector<int32_t>* pathOf) {
  std::vector<Trajectory> out;
  if (pathOf) pathOf->clear();
  const auto keep = [&](Trajectory t, size_t p) {
    if (t.empty()) return;
    out.push_back(std::move(t));
    if (pathOf) pathOf->push_back(static_cast<int32_t>(p));
  };
  for (size_t p = 0; p < split.paths.size(); ++p) {
    Rng rng = Rng::forItem(seed, p);
    const int32_t scan = split.scanOfPath[p];
    for (int32_t k = 0; k < headings; ++k) {
      const int32_t h0 = k == 0 ? split.startHeading[p] : static_cast<int32_t>(rng.uniformInt(0, kHeadingCount - 1));
      keep(walk(w, scan, split.paths[p], h0), p);
      if (train && perturbP > 0) keep(walk(w, scan, perturb(w.graphs.graph(scan), split.paths[p], perturbP, rng), h0), p);
    }
  }
  return out;
}

// Tensors of step t of a batch of trajectories (rows past a trajectory's end are padding).

StepBatch stepBatch(const Gathered& d, const std::vector<const Trajectory*>& batch, size_t t) {
  const int64_t b = static_cast<int64_t>(batch.size());
  StepBatch s;
  s.features = torch::zeros({b, kHeadingCount, d.dim});
  s.depth = torch::zeros({b, kHeadingCount});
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
  const int64_t rowFloats = kHeadingCount * d.dim;
  for (int64_t i = 0; i < b; ++i) {
    const Trajectory& tr = *batch[i];
    if (t >= tr.size()) continue;
    const StepRef& st = tr[t];
    std::copy_n(d.features.data() + st.row * rowFloats, rowFloats, f + i * rowFloats);
    std::copy_n(d.depth.data() + st.row * kHeadingCount, kHeadingCount, dep + i * kHeadingCount);
    head[i] = static_cast<float>(st.heading * kViewIncrementRad);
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


std::vector<std::vector<const Trajectory*>> trajectoryBatches(const std::vector<Trajectory>& all, int32_t size, uint64_t seed,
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


}  // namespace winnav::train::detail
