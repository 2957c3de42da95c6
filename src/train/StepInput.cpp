#include "StepInput.h"

#include <algorithm>
#include <cmath>

#include "winnav/core/ViewGrid.h"

namespace winnav::train::detail {

namespace {

// [cos θ, sin θ, cos φ, sin φ] into dst[0..4).
void putAngle(float* dst, double heading, double elevation) {
  dst[0] = static_cast<float>(std::cos(heading));
  dst[1] = static_cast<float>(std::sin(heading));
  dst[2] = static_cast<float>(std::cos(elevation));
  dst[3] = static_cast<float>(std::sin(elevation));
}

// The share of `pieces` that occur in `instruction` (0 for no pieces).
float mentioned(const std::vector<int64_t>& pieces, const std::vector<int64_t>& instruction) {
  if (pieces.empty()) return 0.0f;
  int64_t found = 0;
  for (const int64_t p : pieces) found += std::find(instruction.begin(), instruction.end(), p) != instruction.end() ? 1 : 0;
  return static_cast<float>(found) / static_cast<float>(pieces.size());
}

std::string keyOf(const graph::NavGraph& g, graph::NodeId node) {
  return features::featureKey(g.scan(), g.viewpointId(node));
}

}  // namespace

void fillObservationTokens(models::NavStepInput& in, const sim::BatchObservation& obs,
                           const std::vector<ItemFrame>& frames, const features::FeatureStore& store, int64_t cmax) {
  const int64_t b = obs.batchSize, d = store.dim(), o = 1 + cmax + kNumViews;
  in.obsFeat = torch::zeros({b, o, d});
  in.obsAngle = torch::zeros({b, o, 4});
  in.obsType = torch::zeros({b, o}, torch::kInt64);
  in.obsPos = torch::zeros({b, o, 3});
  in.obsMask = torch::zeros({b, o}, torch::kBool);
  in.obsAction = torch::zeros({b, o}, torch::kBool);
  auto feat = in.obsFeat.accessor<float, 3>();
  auto ang = in.obsAngle.accessor<float, 3>();
  auto typ = in.obsType.accessor<int64_t, 2>();
  auto pos = in.obsPos.accessor<float, 3>();
  auto msk = in.obsMask.accessor<bool, 2>();
  auto act = in.obsAction.accessor<bool, 2>();
  for (int32_t i = 0; i < b; ++i) {
    if (!obs.active[i]) continue;
    const ItemFrame& fr = frames[i];
    const graph::NodeId node = obs.node[i];
    const graph::Vec3& here = fr.graph->position(node);
    const float* f = store.features(keyOf(*fr.graph, node));
    const double agentHeading = obs.headingRad[i];
    std::vector<uint8_t> candView(kNumViews, 0);
    auto setSlot = [&](int64_t s, int32_t view, double relH, double relE, int64_t type, const graph::Vec3& p) {
      if (view >= 0) std::copy_n(f + view * d, d, &feat[i][s][0]);
      putAngle(&ang[i][s][0], relH, relE);
      typ[i][s] = type;
      pos[i][s][0] = static_cast<float>(p.x - fr.start.x);
      pos[i][s][1] = static_cast<float>(p.y - fr.start.y);
      pos[i][s][2] = static_cast<float>(p.z - fr.start.z);
      msk[i][s] = true;
    };
    setSlot(0, -1, 0, 0, models::kTokStop, here);
    act[i][0] = true;
    for (int32_t k = 0; k < obs.numCandidates[i]; ++k) {
      const size_t ci = static_cast<size_t>(i) * obs.maxCandidates + k;
      const int32_t view = obs.candPointId[ci];
      candView[view] = 1;
      setSlot(1 + k, view, obs.candHeadingRad[ci], obs.candElevationRad[ci], models::kTokCandidate,
              fr.graph->position(obs.candNode[ci]));
      act[i][1 + k] = true;
    }
    for (int32_t v = 0; v < kNumViews; ++v) {
      if (candView[v]) continue;
      setSlot(1 + cmax + v, v, wrapPi(viewHeadingRad(v) - agentHeading), viewElevationRad(v) - obs.elevationRad[i],
              models::kTokOther, here);
    }
  }
}

void fillObjectTokens(models::NavStepInput& in, const sim::BatchObservation& obs, const std::vector<ItemFrame>& frames,
                      const sim::ObjectIndex& objects,
                      const std::vector<std::unordered_map<int64_t, ObjectWords>>& words, int32_t maxObjects,
                      const std::vector<const std::vector<int64_t>*>& instructions,
                      std::vector<std::vector<int64_t>>& objIds) {
  const int64_t b = obs.batchSize;
  objIds.assign(static_cast<size_t>(b), {});
  std::vector<std::vector<const sim::SeenObject*>> chosen(static_cast<size_t>(b));
  int64_t k = 0;
  for (int32_t i = 0; i < b; ++i) {
    if (!obs.active[i]) continue;
    auto& mine = chosen[static_cast<size_t>(i)];
    for (const sim::SeenObject& o : objects.seenObjects(frames[i].scanIndex, obs.node[i])) mine.push_back(&o);
    std::stable_sort(mine.begin(), mine.end(),
                     [](const sim::SeenObject* x, const sim::SeenObject* y) { return x->area() > y->area(); });
    if (mine.size() > static_cast<size_t>(maxObjects)) mine.resize(static_cast<size_t>(maxObjects));
    k = std::max<int64_t>(k, static_cast<int64_t>(mine.size()));
  }
  constexpr int64_t kCategories = models::NavAgentOptions::kObjectCategories;
  in.objFeat = torch::zeros({b, k, models::NavAgentOptions::objectFeatureDim()});
  in.objAngle = torch::zeros({b, k, 4});
  in.objName = torch::zeros({b, k, kObjectNamePieces}, torch::kInt64);
  in.objMask = torch::zeros({b, k}, torch::kBool);
  if (k == 0) return;
  auto feat = in.objFeat.accessor<float, 3>();
  auto ang = in.objAngle.accessor<float, 3>();
  auto name = in.objName.accessor<int64_t, 3>();
  auto msk = in.objMask.accessor<bool, 2>();
  // Pixels to angles: the 640x480 camera's focal length for a 60° vertical field of view.
  const double focalPx = 240.0 / std::tan(M_PI / 6);
  for (int32_t i = 0; i < b; ++i) {
    const auto& mine = chosen[static_cast<size_t>(i)];
    const auto& scanWords = words[static_cast<size_t>(frames[i].scanIndex)];
    for (size_t j = 0; j < mine.size(); ++j) {
      const sim::SeenObject& o = *mine[j];
      objIds[static_cast<size_t>(i)].push_back(o.objId);
      const ObjectWords& w = scanWords.at(o.objId);
      const auto& box = o.boxPx;
      feat[i][j][std::clamp<int64_t>(w.category, 0, kCategories - 1)] = 1.0f;
      feat[i][j][kCategories] = static_cast<float>(o.area());
      feat[i][j][kCategories + 1] = box[2] / 640.0f;
      feat[i][j][kCategories + 2] = box[3] / 480.0f;
      feat[i][j][kCategories + 3] = static_cast<float>(o.views) / kNumViews;
      feat[i][j][models::NavAgentOptions::kObjectNameMention] = mentioned(w.nameIds, *instructions[static_cast<size_t>(i)]);
      feat[i][j][models::NavAgentOptions::kObjectCategoryMention] =
          mentioned(w.categoryIds, *instructions[static_cast<size_t>(i)]);
      const double dx = box[0] + box[2] / 2.0 - 320.0, dy = box[1] + box[3] / 2.0 - 240.0;
      const double heading = viewHeadingRad(o.view) + std::atan2(dx, focalPx) - obs.headingRad[i];
      const double elevation = viewElevationRad(o.view) - std::atan2(dy, focalPx) - obs.elevationRad[i];
      putAngle(&ang[i][j][0], wrapPi(heading), elevation);
      for (size_t p = 0; p < w.nameIds.size() && p < static_cast<size_t>(kObjectNamePieces); ++p) {
        name[i][j][static_cast<int64_t>(p)] = w.nameIds[p];
      }
      msk[i][j] = true;
    }
  }
}

int64_t maskStopsWithoutMention(models::NavStepInput& in, float minShare) {
  constexpr int64_t kName = models::NavAgentOptions::kObjectNameMention;
  constexpr int64_t kCategory = models::NavAgentOptions::kObjectCategoryMention;
  const int64_t b = in.obsAction.size(0), o = in.obsAction.size(1), k = in.objMask.size(1);
  auto act = in.obsAction.accessor<bool, 2>();
  const auto msk = in.objMask.accessor<bool, 2>();
  const auto feat = in.objFeat.accessor<float, 3>();
  int64_t gated = 0;
  for (int64_t i = 0; i < b; ++i) {
    if (!act[i][0]) continue;
    bool named = false;
    for (int64_t j = 0; j < k && !named; ++j) {
      named = msk[i][j] && (feat[i][j][kName] >= minShare || feat[i][j][kCategory] >= minShare);
    }
    if (named) continue;
    bool other = false;
    for (int64_t s = 1; s < o && !other; ++s) other = act[i][s];
    if (!other) continue;
    act[i][0] = false;
    ++gated;
  }
  return gated;
}

EgoSectors::EgoSectors(const EgoGrid& grid) {
  bearingRad_.resize(static_cast<size_t>(grid.cells()));
  rangeM_.resize(static_cast<size_t>(grid.cells()));
  for (int32_t r = 0; r < grid.grid; ++r) {
    for (int32_t col = 0; col < grid.grid; ++col) {
      bearingRad_[r * grid.grid + col] = grid.bearingRad(r, col);
      rangeM_[r * grid.grid + col] = grid.rangeM(r, col);
    }
  }
}

void EgoSectors::average(const float* ego, double relHeadingRad, int32_t roomType, float* dst, float& prior) const {
  float n = 0;
  double q = 0;
  for (size_t k = 0; k < bearingRad_.size(); ++k) {
    if (rangeM_[k] == 0 || std::abs(wrapPi(bearingRad_[k] - relHeadingRad)) > kViewIncrementRad + 1e-9) continue;
    const float* p = ego + k * kMapClasses;
    for (int64_t cl = 0; cl < kMapClasses; ++cl) dst[cl] += p[cl];
    if (roomType >= 0) q += p[roomType];
    ++n;
  }
  if (n > 0) {
    for (int64_t cl = 0; cl < kMapClasses; ++cl) dst[cl] /= n;
    if (roomType >= 0) prior = static_cast<float>(q / n);
  }
}

torch::Tensor fillViewRooms(torch::Tensor& viewRoom, const sim::BatchObservation& obs,
                            const std::vector<ItemFrame>& frames, const torch::Tensor& ego, const EgoSectors& sectors,
                            int64_t cmax, const std::vector<int32_t>& instructedRoom) {
  const int64_t b = obs.batchSize, o = 1 + cmax + kNumViews, cells = ego.size(1);
  viewRoom = torch::zeros({b, o, kMapClasses + 4});
  torch::Tensor roomPrior = torch::ones({b, o});
  auto priorAt = roomPrior.accessor<float, 2>();
  const float* maps = ego.data_ptr<float>();
  for (int32_t i = 0; i < b; ++i) {
    if (!obs.active[i]) continue;
    const ItemFrame& fr = frames[i];
    const graph::Vec3& here = fr.graph->position(obs.node[i]);
    const float* mine = maps + i * cells * kMapClasses;
    auto vr = viewRoom[i];
    const int32_t instructed = instructedRoom[i];
    float* stop = vr[0].data_ptr<float>();
    const float* centre = mine + (cells / 2) * kMapClasses;
    std::copy_n(centre, kMapClasses, stop);
    if (instructed >= 0) priorAt[i][0] = stop[kMapClasses] = centre[instructed];
    for (int32_t k = 0; k < obs.numCandidates[i]; ++k) {
      const size_t ci = static_cast<size_t>(i) * obs.maxCandidates + k;
      float* dst = vr[1 + k].data_ptr<float>();
      sectors.average(mine, obs.candHeadingRad[ci], instructed, dst, priorAt[i][1 + k]);
      if (instructed >= 0) dst[kMapClasses] = priorAt[i][1 + k];
      const graph::Vec3& cp = fr.graph->position(obs.candNode[ci]);
      dst[kMapClasses + 1] = static_cast<float>(std::cos(obs.candHeadingRad[ci]));
      dst[kMapClasses + 2] = static_cast<float>(std::sin(obs.candHeadingRad[ci]));
      dst[kMapClasses + 3] = static_cast<float>(std::hypot(cp.x - here.x, cp.y - here.y) / 3.0);
    }
  }
  return roomPrior;
}

void fillHistoryTokens(models::NavStepInput& in, const sim::BatchObservation& obs, const std::vector<ItemFrame>& frames,
                       const std::vector<ItemHistory>& histories, const features::FeatureStore& store, int32_t t) {
  const int64_t b = obs.batchSize, d = store.dim(), n = t + 1;
  in.histFeat = torch::zeros({b, d});
  in.histAngle = torch::zeros({b, 4});
  in.histPos = torch::zeros({b, 3});
  in.step = torch::full({b}, static_cast<int64_t>(t), torch::kInt64);
  in.histValid = torch::zeros({b, n}, torch::kBool);
  in.histAdjacency = torch::zeros({b, n, n}, torch::kBool);
  in.histAction = torch::zeros({b, n}, torch::kBool);
  auto valid = in.histValid.accessor<bool, 2>();
  auto adj = in.histAdjacency.accessor<bool, 3>();
  auto hact = in.histAction.accessor<bool, 2>();
  for (int32_t i = 0; i < b; ++i) {
    if (!obs.active[i]) continue;
    const ItemFrame& fr = frames[i];
    const ItemHistory& h = histories[i];
    const graph::NodeId node = obs.node[i];
    const float* f = store.features(keyOf(*fr.graph, node));
    float* hf = in.histFeat[i].data_ptr<float>();
    for (int32_t v = 0; v < kNumViews; ++v) {
      for (int64_t k = 0; k < d; ++k) hf[k] += f[v * d + k] / kNumViews;
    }
    putAngle(in.histAngle[i].data_ptr<float>(), wrapPi(obs.headingRad[i] - fr.startHeadingRad), obs.elevationRad[i]);
    const graph::Vec3& here = fr.graph->position(node);
    in.histPos[i][0] = static_cast<float>(here.x - fr.start.x);
    in.histPos[i][1] = static_cast<float>(here.y - fr.start.y);
    in.histPos[i][2] = static_cast<float>(here.z - fr.start.z);
    for (int64_t a = 0; a < n; ++a) {
      valid[i][a] = h.valid[a] != 0;
      hact[i][a] = valid[i][a] && h.nodes[a] != node;
      for (int64_t c = 0; c < n; ++c) {
        adj[i][a][c] = h.nodes[a] == h.nodes[c] || fr.graph->isEdge(h.nodes[a], h.nodes[c]);
      }
    }
  }
}

SceneMapAccumulator::SceneMapAccumulator(int32_t batch, const EgoGrid& ego, const SceneGrid& scene)
    : ego_(ego),
      scene_(scene),
      sum_(static_cast<size_t>(batch), std::vector<float>(static_cast<size_t>(scene.cells() * kMapClasses), 0.0f)),
      count_(static_cast<size_t>(batch), std::vector<float>(static_cast<size_t>(scene.cells()), 0.0f)) {}

void SceneMapAccumulator::add(int32_t b, const graph::Vec3& here, double headingRad, const graph::Vec3& start,
                              const float* ego) {
  std::vector<float>& sum = sum_[b];
  std::vector<float>& count = count_[b];
  for (int32_t r = 0; r < ego_.grid; ++r) {
    for (int32_t col = 0; col < ego_.grid; ++col) {
      double cx = 0, cy = 0;
      ego_.cellCentre(here.x, here.y, headingRad, r, col, cx, cy);
      const int32_t cell = scene_.cellOf(cx - start.x, cy - start.y);
      const float* p = ego + (r * ego_.grid + col) * kMapClasses;
      float mass = 0;
      for (int64_t cl = 0; cl < kMapClasses; ++cl) mass += p[cl];
      if (mass <= 0) continue;  // unknown ground-truth cell
      for (int64_t cl = 0; cl < kMapClasses; ++cl) sum[cell * kMapClasses + cl] += p[cl];
      count[cell] += 1;
    }
  }
}

torch::Tensor SceneMapAccumulator::map(const std::vector<int32_t>& instructedRoom) const {
  const int64_t b = static_cast<int64_t>(sum_.size()), g2 = scene_.cells();
  torch::Tensor out = torch::zeros({b, g2, kMapClasses + 2});
  for (int64_t i = 0; i < b; ++i) {
    auto sm = out[i];
    for (int64_t cell = 0; cell < g2; ++cell) {
      const float n = count_[i][cell];
      if (n <= 0) continue;
      float* dst = sm[cell].data_ptr<float>();
      for (int64_t cl = 0; cl < kMapClasses; ++cl) dst[cl] = sum_[i][cell * kMapClasses + cl] / n;
      if (instructedRoom[i] >= 0) dst[kMapClasses] = dst[instructedRoom[i]];
      dst[kMapClasses + 1] = std::log1p(n);
    }
  }
  return out;
}

}  // namespace winnav::train::detail
