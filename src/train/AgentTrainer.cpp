#include "winnav/train/AgentTrainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <optional>
#include <utility>

#include "RunFiles.h"
#include "Threads.h"
#include "LocalityIo.h"
#include "winnav/agents/ExploredGraph.h"
#include "winnav/core/Error.h"
#include "winnav/core/Rng.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/eval/Metrics.h"
#include "winnav/eval/Reward.h"
#include "winnav/eval/TaskData.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/knowledge/Adjacency.h"
#include "winnav/knowledge/LocalityMap.h"
#include "winnav/knowledge/LocalityMapTable.h"
#include "winnav/models/NavAgent.h"
#include "winnav/sim/BatchEnv.h"
#include "winnav/text/Tokenizer.h"

namespace winnav::train {
namespace fs = std::filesystem;

namespace {

using detail::atomicTorchSave;
using detail::atomicWriteText;
using detail::Clock;
using detail::secondsSince;

constexpr int32_t kViews = features::kNumViews, kHorizonFirst = 12, kHorizonViews = 12;
constexpr double kStepRad = 2.0 * M_PI / kHorizonViews;
constexpr int64_t kNumClasses = knowledge::kNumRoomTypes + 1;  // + none
constexpr int64_t kIgnore = -100;
const char* const kSelectionRule = "best val_unseen SPL over validations (ties: the earlier)";

enum class MapSource { kPredicted, kGroundTruth, kRandom, kRandomDirection };

MapSource parseMapSource(const std::string& s) {
  if (s == "predicted") return MapSource::kPredicted;
  if (s == "gt") return MapSource::kGroundTruth;
  if (s == "random") return MapSource::kRandom;
  if (s == "random-dir") return MapSource::kRandomDirection;
  throw Error("agent: unknown map source '" + s + "' (expected predicted, gt, random or random-dir)");
}

int32_t headingIndex(double rad) {
  const auto steps = static_cast<int64_t>(std::llround(rad / kStepRad));
  return static_cast<int32_t>(((steps % kHorizonViews) + kHorizonViews) % kHorizonViews);
}

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }


// One split with what the rollouts need per instruction.
struct SplitData {
  eval::TaskData task;
  std::vector<std::vector<int64_t>> ids;  // WordPiece ids with [CLS]/[SEP]
  std::vector<int32_t> roomType;          // instructed room type or −1
};

// Everything a rollout reads, shared by training, running and scoring.
struct Context {
  AgentTrainConfig config;
  models::AgentKind kind = models::AgentKind::kTdStp;
  MapSource map = MapSource::kPredicted;
  fs::path root;
  std::unique_ptr<features::InMemoryStore> store;
  std::optional<text::WordPieceTokenizer> tokenizer;
  mutable std::optional<detail::FrozenPredictor> predictor;  // stepping a module is not const
  std::optional<knowledge::LocalityMapTable> table;  // gt / random-dir maps
  knowledge::LocalityMapConfig mapConfig;
  torch::Device device{torch::kCPU};
};

models::NavAgentOptions agentOptions(const Context& c) {
  models::NavAgentOptions o = c.config.profile == "paper"
                                  ? models::NavAgentOptions::paper(c.kind, c.store->dim())
                                  : models::NavAgentOptions::small(c.kind, c.store->dim());
  o.text.vocabSize = static_cast<int64_t>(c.tokenizer->size());
  o.dropout = c.config.dropout;
  o.text.dropout = c.config.dropout;
  o.featureDropout = c.config.featureDropout;
  o.maxSteps = std::max<int64_t>(o.maxSteps, c.config.maxActions + 1);
  return o;
}

SplitData loadSplit(const Context& c, const std::string& split, int32_t maxEpisodes) {
  SplitData d{eval::TaskData::load(c.root, io::Task::kR2R, split), {}, {}};
  if (maxEpisodes > 0 && d.task.episodes.size() > static_cast<size_t>(maxEpisodes)) {
    std::vector<io::EpisodeRecord> records;
    // Keep whole records (all instructions of a path) up to the limit.
    size_t count = 0;
    for (const io::EpisodeRecord& r : d.task.episodes.records()) {
      if (count >= static_cast<size_t>(maxEpisodes)) break;
      records.push_back(r);
      count += r.instructions.size();
    }
    d.task.episodes = sim::EpisodeSet::resolve(std::move(records), io::Task::kR2R, d.task.episodesFile.string(),
                                               d.task.graphs);
  }
  WINNAV_CHECK(d.task.episodes.size() > 0, d.task.episodesFile.string(), ": no instructions");
  for (size_t i = 0; i < d.task.episodes.size(); ++i) {
    const sim::Episode& ep = d.task.episodes[i];
    const std::string& instr = d.task.episodes.records()[ep.record].instructions[ep.instruction];
    const auto enc = c.tokenizer->encode(instr, c.config.maxInstrTokens);
    d.ids.emplace_back(enc.ids.begin(), enc.ids.end());
    d.roomType.push_back(knowledge::instructedRoomType(instr));
  }
  return d;
}

Context loadContext(const fs::path& root, const AgentTrainConfig& config, const AgentProgressFn& progress) {
  config.validate();
  Context c;
  c.config = config;
  c.root = root;
  c.kind = models::parseAgentKind(config.agent);
  c.map = parseMapSource(config.map);
  if (config.device == "cuda") {
    WINNAV_CHECK(torch::cuda::is_available(), "agent: --device cuda, but LibTorch sees no CUDA device");
    c.device = torch::Device(torch::kCUDA);
  }
  WINNAV_CHECK(fs::exists(config.features), config.features.string(),
               ": no such features file (build one with: winnav features build --data ", root.string(), ")");
  c.store = features::loadStore(config.features);
  const fs::path vocab = config.vocab.empty() ? text::defaultVocabulary() : config.vocab;
  WINNAV_CHECK(!vocab.empty(), "agent: no vocabulary (../shared/data/bert-base-uncased/vocab.txt is absent; give --vocab)");
  c.tokenizer = text::WordPieceTokenizer::load(vocab);
  if (models::usesLocality(c.kind)) {
    WINNAV_CHECK(!config.locality.empty(), "agent ", config.agent,
                 ": needs a Locality Predictor run (--locality RUN, from: winnav locality train)");
    c.predictor = detail::loadFrozenPredictor(config.locality);
    WINNAV_CHECK(c.predictor->featureDim == c.store->dim(), (config.locality / "config.json").string(),
                 ": the predictor was trained on features of D=", c.predictor->featureDim, ", ",
                 config.features.string(), " has D=", c.store->dim());
    c.predictor->net->to(c.device);
    c.mapConfig.grid = c.predictor->grid;
    c.mapConfig.cellM = c.predictor->cellM;
    if (c.map == MapSource::kGroundTruth || c.map == MapSource::kRandomDirection) {
      if (progress) progress("locality map ground truth for the map source '" + config.map + "'...");
      c.table = knowledge::LocalityMapTable::build(root, c.mapConfig);
    }
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// Rollouts.

enum class Mode { kTeacher, kSample, kGreedy };

struct RolloutResult {
  torch::Tensor loss;  // weighted sum of this pass's losses (undefined for greedy)
  double ilLoss = 0, rlLoss = 0, targetLoss = 0, historyLoss = 0;
  double success = 0;  // fraction of episodes ending within 3 m
  std::vector<std::vector<sim::TrajectoryPoint>> trajectories;
};

// Per-item episode bookkeeping of a rollout.
struct Item {
  const sim::Episode* ep = nullptr;
  const graph::NavGraph* g = nullptr;
  std::optional<agents::ExploredGraph> explored;
  std::vector<graph::NodeId> histNodes;  // node of each history token (one per decision)
  std::vector<float> histPrior;          // WIN + STP: the stop slot's roomPrior at that token
  std::vector<uint8_t> histValid;
  graph::Vec3 start{};
  double startHeading = 0;
  std::vector<float> mapSum, mapCount;  // scene grid accumulators [G²·C], [G²]
  float predCos = 0, predSin = 0, predStart = 1;  // the predictor's previous-move input
  std::vector<graph::NodeId> path;       // every hop, for nDTW
  int32_t goalCell = 0;
};

// [cos θ, sin θ, cos φ, sin φ] into dst[0..4).
void putAngle(float* dst, double heading, double elevation) {
  dst[0] = static_cast<float>(std::cos(heading));
  dst[1] = static_cast<float>(std::sin(heading));
  dst[2] = static_cast<float>(std::cos(elevation));
  dst[3] = static_cast<float>(std::sin(elevation));
}

double viewHeading(int32_t view) { return (view % 12) * kStepRad; }
double viewElevation(int32_t view) { return (view / 12 - 1) * kStepRad; }

class Rollout {
 public:
  Rollout(const Context& c, models::NavAgent& net, const SplitData& split, const std::vector<size_t>& episodes,
          Mode mode, uint64_t noiseSeed)
      : c_(c), net_(net), split_(split), mode_(mode), rng_(noiseSeed), b_(static_cast<int32_t>(episodes.size())) {
    const models::NavAgentOptions& o = net_->options();
    g_ = o.sceneGrid;
    spacing_ = o.sceneSpacingM;
    stp_ = models::usesStp(c_.kind);
    win_ = models::usesLocality(c_.kind);
    sim::EnvConfig ec;
    ec.batchSize = b_;
    ec.maxActions = c_.config.maxActions;
    env_ = std::make_unique<sim::BatchEnv>(split_.task.graphs, *split_.task.tables, ec);
    std::vector<const sim::Episode*> eps;
    for (size_t e : episodes) eps.push_back(&split_.task.episodes[e]);
    env_->reset(eps);
    items_.resize(static_cast<size_t>(b_));
    for (int32_t b = 0; b < b_; ++b) {
      Item& it = items_[b];
      it.ep = eps[b];
      it.g = &split_.task.graphs.graph(it.ep->scanIndex);
      it.explored.emplace(*it.g);
      it.start = it.g->position(it.ep->start);
      it.startHeading = env_->observation().headingRad[b];
      it.mapSum.assign(static_cast<size_t>(g_ * g_ * kNumClasses), 0.0f);
      it.mapCount.assign(static_cast<size_t>(g_ * g_), 0.0f);
      it.path.push_back(it.ep->start);
      if (it.ep->hasReference()) {
        const graph::Vec3& goal = it.g->position(it.ep->goal);
        it.goalCell = sceneCell(goal.x - it.start.x, goal.y - it.start.y);
      }
    }
    // Instructions, padded.
    size_t longest = 0;
    for (size_t e : episodes) longest = std::max(longest, split_.ids[e].size());
    torch::Tensor ids = torch::full({b_, static_cast<int64_t>(longest)}, c_.tokenizer->padId(), torch::kInt64);
    torch::Tensor mask = torch::zeros({b_, static_cast<int64_t>(longest)}, torch::kBool);
    for (int32_t b = 0; b < b_; ++b) {
      const auto& v = split_.ids[episodes[b]];
      roomType_.push_back(split_.roomType[episodes[b]]);
      for (size_t k = 0; k < v.size(); ++k) {
        ids[b][static_cast<int64_t>(k)] = v[k];
        mask[b][static_cast<int64_t>(k)] = true;
      }
    }
    state_ = net_->start(ids.to(c_.device), mask.to(c_.device));
    if (win_ && c_.map == MapSource::kPredicted) {
      predState_ = c_.predictor->net->initialState(b_, torch::TensorOptions().device(c_.device));
    }
  }

  RolloutResult run();

 private:
  int32_t sceneCell(double dx, double dy) const {
    const double r = static_cast<double>(g_ - 1) / 2.0 * spacing_;
    const auto clampIdx = [&](double v) {
      return static_cast<int32_t>(std::clamp<int64_t>(std::llround((v + r) / spacing_), 0, g_ - 1));
    };
    return clampIdx(dx) * static_cast<int32_t>(g_) + clampIdx(dy);
  }
  torch::Tensor egocentricMaps();  // [B, g·g, C] class probabilities
  void buildInput(models::NavStepInput& in, int64_t cmax, const torch::Tensor& ego);

  const Context& c_;
  models::NavAgent& net_;
  const SplitData& split_;
  Mode mode_;
  Rng rng_;
  int32_t b_;
  int64_t g_ = 5;
  double spacing_ = 6;
  bool stp_ = false, win_ = false;
  std::unique_ptr<sim::BatchEnv> env_;
  std::vector<Item> items_;
  std::vector<int32_t> roomType_;
  models::NavState state_;
  models::LocalityState predState_;
  int32_t t_ = 0;
};

torch::Tensor Rollout::egocentricMaps() {
  const sim::BatchObservation& obs = env_->observation();
  const int32_t cells = c_.mapConfig.grid * c_.mapConfig.grid;
  if (c_.map == MapSource::kPredicted) {
    const int64_t d = c_.store->dim();
    torch::Tensor f = torch::zeros({b_, kHorizonViews, d});
    torch::Tensor depth = torch::zeros({b_, kHorizonViews});
    torch::Tensor heading = torch::zeros({b_});
    torch::Tensor action = torch::zeros({b_, 3});
    for (int32_t b = 0; b < b_; ++b) {
      const Item& it = items_[b];
      const std::string key = features::featureKey(it.g->scan(), it.g->viewpointId(obs.node[b]));
      const float* src = c_.store->features(key);
      std::copy_n(src + kHorizonFirst * d, kHorizonViews * d, f[b].data_ptr<float>());
      if (const float* dep = c_.store->depthM(key)) std::copy_n(dep + kHorizonFirst, kHorizonViews, depth[b].data_ptr<float>());
      heading[b] = static_cast<float>(headingIndex(obs.headingRad[b]) * kStepRad);
      action[b][0] = it.predCos;
      action[b][1] = it.predSin;
      action[b][2] = it.predStart;
    }
    torch::NoGradGuard noGrad;
    const models::LocalityStep s = c_.predictor->net->step(f.to(c_.device), depth.to(c_.device), heading.to(c_.device),
                                                           action.to(c_.device), predState_);
    return torch::softmax(s.logits, -1).to(torch::kCPU);
  }
  torch::Tensor maps = torch::zeros({b_, cells, kNumClasses});
  auto a = maps.accessor<float, 3>();
  for (int32_t b = 0; b < b_; ++b) {
    const Item& it = items_[b];
    if (c_.map == MapSource::kRandom) {
      for (int32_t k = 0; k < cells; ++k) a[b][k][rng_.uniformInt(0, kNumClasses - 1)] = 1.0f;
      continue;
    }
    const std::string key = features::featureKey(it.g->scan(), it.g->viewpointId(obs.node[b]));
    if (!c_.table->contains(key)) continue;
    const int8_t* m = c_.table->map(key, headingIndex(obs.headingRad[b]));
    std::vector<int32_t> where(static_cast<size_t>(cells));
    std::iota(where.begin(), where.end(), 0);
    if (c_.map == MapSource::kRandomDirection) std::shuffle(where.begin(), where.end(), rng_.engine());
    for (int32_t k = 0; k < cells; ++k) {
      if (m[k] == knowledge::kCellUnknown) continue;
      a[b][where[k]][m[k] == knowledge::kCellNone ? kNumClasses - 1 : m[k]] = 1.0f;
    }
  }
  return maps;
}

void Rollout::buildInput(models::NavStepInput& in, int64_t cmax, const torch::Tensor& ego) {
  const sim::BatchObservation& obs = env_->observation();
  const int64_t d = c_.store->dim(), o = 1 + cmax + kViews;
  in.obsFeat = torch::zeros({b_, o, d});
  in.obsAngle = torch::zeros({b_, o, 4});
  in.obsType = torch::zeros({b_, o}, torch::kInt64);
  in.obsPos = torch::zeros({b_, o, 3});
  in.obsMask = torch::zeros({b_, o}, torch::kBool);
  in.obsAction = torch::zeros({b_, o}, torch::kBool);
  auto feat = in.obsFeat.accessor<float, 3>();
  auto ang = in.obsAngle.accessor<float, 3>();
  auto typ = in.obsType.accessor<int64_t, 2>();
  auto pos = in.obsPos.accessor<float, 3>();
  auto msk = in.obsMask.accessor<bool, 2>();
  auto act = in.obsAction.accessor<bool, 2>();
  const int32_t mg = c_.mapConfig.grid, cells = mg * mg;
  torch::Tensor viewRoom, roomPrior = torch::ones({b_, win_ ? o : 0});
  if (win_) viewRoom = torch::zeros({b_, o, kNumClasses + 4});
  auto priorAt = roomPrior.accessor<float, 2>();
  // Egocentric cell bearings (relative to the agent's heading) for the per-view sectors.
  std::vector<double> cellBearing(static_cast<size_t>(cells)), cellDist(static_cast<size_t>(cells));
  for (int32_t r = 0; r < mg; ++r) {
    for (int32_t col = 0; col < mg; ++col) {
      const double ahead = (mg / 2 - r) * c_.mapConfig.cellM, right = (col - mg / 2) * c_.mapConfig.cellM;
      cellBearing[r * mg + col] = std::atan2(right, ahead);
      cellDist[r * mg + col] = std::hypot(ahead, right);
    }
  }
  auto sector = [&](int32_t b, double relHeading, float* dst, int32_t roomType, float& prior) {
    const auto e = ego[b];
    float n = 0;
    double q = 0;
    for (int32_t k = 0; k < cells; ++k) {
      if (cellDist[k] == 0 || std::abs(wrapAngle(cellBearing[k] - relHeading)) > M_PI / 6 + 1e-9) continue;
      const float* p = e[k].data_ptr<float>();
      for (int64_t cl = 0; cl < kNumClasses; ++cl) dst[cl] += p[cl];
      if (roomType >= 0) q += p[roomType];
      ++n;
    }
    if (n > 0) {
      for (int64_t cl = 0; cl < kNumClasses; ++cl) dst[cl] /= n;
      if (roomType >= 0) prior = static_cast<float>(q / n);
    }
  };
  const torch::Tensor egoC = win_ ? ego.contiguous() : ego;
  for (int32_t b = 0; b < b_; ++b) {
    if (!obs.active[b]) continue;
    const Item& it = items_[b];
    const graph::NodeId node = obs.node[b];
    const graph::Vec3& here = it.g->position(node);
    const float* f = c_.store->features(features::featureKey(it.g->scan(), it.g->viewpointId(node)));
    const double agentHeading = obs.headingRad[b];
    std::vector<uint8_t> candView(kViews, 0);
    auto setSlot = [&](int64_t s, int32_t view, double relH, double relE, int64_t type, const graph::Vec3& p) {
      if (view >= 0) std::copy_n(f + view * d, d, &feat[b][s][0]);
      putAngle(&ang[b][s][0], relH, relE);
      typ[b][s] = type;
      pos[b][s][0] = static_cast<float>(p.x - it.start.x);
      pos[b][s][1] = static_cast<float>(p.y - it.start.y);
      pos[b][s][2] = static_cast<float>(p.z - it.start.z);
      msk[b][s] = true;
    };
    // Stop: the agent's own position, no view feature.
    setSlot(0, -1, 0, 0, models::kTokStop, here);
    act[b][0] = true;
    for (int32_t k = 0; k < obs.numCandidates[b]; ++k) {
      const size_t ci = static_cast<size_t>(b) * obs.maxCandidates + k;
      const int32_t view = obs.candPointId[ci];
      candView[view] = 1;
      setSlot(1 + k, view, obs.candHeadingRad[ci], obs.candElevationRad[ci], models::kTokCandidate,
              it.g->position(obs.candNode[ci]));
      act[b][1 + k] = true;
    }
    for (int32_t v = 0; v < kViews; ++v) {
      if (candView[v]) continue;
      setSlot(1 + cmax + v, v, wrapAngle(viewHeading(v) - agentHeading), viewElevation(v) - obs.elevationRad[b],
              models::kTokOther, here);
    }
    if (win_) {
      // Per slot: the room-type distribution (the stop slot: the agent's own cell; a candidate:
      // its 60-degree sector), the probability of the instructed room type there (0 when the
      // instruction names none), and a candidate's direction and distance.
      auto vr = viewRoom[b];
      const int32_t instructed = roomType_[b];
      float* stop = vr[0].data_ptr<float>();
      const float* centre = egoC[b][cells / 2].data_ptr<float>();
      std::copy_n(centre, kNumClasses, stop);
      if (instructed >= 0) priorAt[b][0] = stop[kNumClasses] = centre[instructed];
      for (int32_t k = 0; k < obs.numCandidates[b]; ++k) {
        const size_t ci = static_cast<size_t>(b) * obs.maxCandidates + k;
        float* dst = vr[1 + k].data_ptr<float>();
        sector(b, obs.candHeadingRad[ci], dst, instructed, priorAt[b][1 + k]);
        if (instructed >= 0) dst[kNumClasses] = priorAt[b][1 + k];
        const graph::Vec3& cp = it.g->position(obs.candNode[ci]);
        dst[kNumClasses + 1] = static_cast<float>(std::cos(obs.candHeadingRad[ci]));
        dst[kNumClasses + 2] = static_cast<float>(std::sin(obs.candHeadingRad[ci]));
        dst[kNumClasses + 3] = static_cast<float>(std::hypot(cp.x - here.x, cp.y - here.y) / 3.0);
      }
    }
  }
  if (win_) {
    in.viewRoom = viewRoom.to(c_.device);
    in.roomPrior = roomPrior.to(c_.device);
  }
  if (!stp_) return;
  // This step's history token and the history masks.
  in.histFeat = torch::zeros({b_, d});
  in.histAngle = torch::zeros({b_, 4});
  in.histPos = torch::zeros({b_, 3});
  in.step = torch::full({b_}, static_cast<int64_t>(t_), torch::kInt64);
  const int64_t n = t_ + 1;
  in.histValid = torch::zeros({b_, n}, torch::kBool);
  in.histAdjacency = torch::zeros({b_, n, n}, torch::kBool);
  in.histAction = torch::zeros({b_, n}, torch::kBool);
  for (int32_t b = 0; b < b_; ++b) {
    Item& it = items_[b];
    const graph::NodeId node = obs.node[b];
    it.histNodes.push_back(node);
    it.histValid.push_back(obs.active[b]);
    if (win_) it.histPrior.push_back(priorAt[b][0]);
    if (!obs.active[b]) continue;
    it.explored->visit(node);
    const float* f = c_.store->features(features::featureKey(it.g->scan(), it.g->viewpointId(node)));
    float* hf = in.histFeat[b].data_ptr<float>();
    for (int32_t v = 0; v < kViews; ++v) {
      for (int64_t k = 0; k < d; ++k) hf[k] += f[v * d + k] / kViews;
    }
    putAngle(in.histAngle[b].data_ptr<float>(), wrapAngle(obs.headingRad[b] - it.startHeading), obs.elevationRad[b]);
    const graph::Vec3& here = it.g->position(node);
    in.histPos[b][0] = static_cast<float>(here.x - it.start.x);
    in.histPos[b][1] = static_cast<float>(here.y - it.start.y);
    in.histPos[b][2] = static_cast<float>(here.z - it.start.z);
    auto valid = in.histValid.accessor<bool, 2>();
    auto adj = in.histAdjacency.accessor<bool, 3>();
    auto hact = in.histAction.accessor<bool, 2>();
    for (int64_t i = 0; i < n; ++i) {
      valid[b][i] = it.histValid[i] != 0;
      hact[b][i] = valid[b][i] && it.histNodes[i] != node;
      for (int64_t j = 0; j < n; ++j) {
        adj[b][i][j] = it.histNodes[i] == it.histNodes[j] || it.g->isEdge(it.histNodes[i], it.histNodes[j]);
      }
    }
  }
  in.histFeat = in.histFeat.to(c_.device);
  in.histAngle = in.histAngle.to(c_.device);
  in.histPos = in.histPos.to(c_.device);
  in.step = in.step.to(c_.device);
  in.histValid = in.histValid.to(c_.device);
  in.histAdjacency = in.histAdjacency.to(c_.device);
  in.histAction = in.histAction.to(c_.device);
  if (c_.kind != models::AgentKind::kWinStp) return;
  in.histPrior = torch::ones({b_, n});
  for (int32_t b = 0; b < b_; ++b) {
    std::copy(items_[b].histPrior.begin(), items_[b].histPrior.end(), in.histPrior[b].data_ptr<float>());
  }
  in.histPrior = in.histPrior.to(c_.device);
  // The egocentric map moved onto the scene grid by the agent's pose, averaged per cell.
  const int64_t g2 = g_ * g_;
  torch::Tensor sceneMap = torch::zeros({b_, g2, kNumClasses + 2});
  for (int32_t b = 0; b < b_; ++b) {
    Item& it = items_[b];
    if (obs.active[b]) {
      const graph::Vec3& here = it.g->position(obs.node[b]);
      const double heading = headingIndex(obs.headingRad[b]) * kStepRad;
      for (int32_t r = 0; r < mg; ++r) {
        for (int32_t col = 0; col < mg; ++col) {
          double cx = 0, cy = 0;
          knowledge::cellCentre(c_.mapConfig, here.x, here.y, heading, r, col, cx, cy);
          const int32_t cell = sceneCell(cx - it.start.x, cy - it.start.y);
          const float* p = egoC[b][r * mg + col].data_ptr<float>();
          float mass = 0;
          for (int64_t cl = 0; cl < kNumClasses; ++cl) mass += p[cl];
          if (mass <= 0) continue;  // unknown ground-truth cell
          for (int64_t cl = 0; cl < kNumClasses; ++cl) it.mapSum[cell * kNumClasses + cl] += p[cl];
          it.mapCount[cell] += 1;
        }
      }
    }
    auto sm = sceneMap[b];
    for (int64_t cell = 0; cell < g2; ++cell) {
      if (it.mapCount[cell] <= 0) continue;
      float* dst = sm[cell].data_ptr<float>();
      for (int64_t cl = 0; cl < kNumClasses; ++cl) dst[cl] = it.mapSum[cell * kNumClasses + cl] / it.mapCount[cell];
      if (roomType_[b] >= 0) dst[kNumClasses] = dst[roomType_[b]];
      dst[kNumClasses + 1] = std::log1p(it.mapCount[cell]);
    }
  }
  in.sceneMap = sceneMap.to(c_.device);
}

RolloutResult Rollout::run() {
  const sim::BatchObservation& obs = env_->observation();
  const bool train = mode_ != Mode::kGreedy;
  const AgentTrainConfig& cfg = c_.config;
  torch::Tensor il = torch::zeros({}, torch::TensorOptions().device(c_.device));
  torch::Tensor target = il.clone(), history = il.clone();
  std::vector<torch::Tensor> logProbs, values, entropies;
  std::vector<std::vector<float>> rewards, masks;
  std::vector<std::vector<graph::NodeId>> routes(static_cast<size_t>(b_));
  std::vector<uint8_t> stopped(static_cast<size_t>(b_), 0);
  for (t_ = 0; !env_->allDone(); ++t_) {
    int64_t cmax = 0;
    for (int32_t b = 0; b < b_; ++b) cmax = std::max<int64_t>(cmax, obs.active[b] ? obs.numCandidates[b] : 0);
    const torch::Tensor ego = win_ ? egocentricMaps() : torch::Tensor();
    models::NavStepInput in;
    buildInput(in, cmax, ego);
    for (torch::Tensor* t : {&in.obsFeat, &in.obsAngle, &in.obsType, &in.obsPos, &in.obsMask, &in.obsAction}) {
      *t = t->to(c_.device);
    }
    const models::NavStepOutput out = net_->step(in, state_);
    const int64_t n = out.historyTokens, a = out.logits.size(1);
    // Anti-oscillation penalty of the global action space (STP). It shapes what is chosen;
    // the imitation losses read the unpenalised logits, so that a teacher target the penalty
    // pushes to −100 does not dominate the loss (a pitfall of the reference code).
    torch::Tensor logits = out.logits;
    if (stp_) {
      torch::Tensor penalty = torch::zeros({b_, a});
      auto pa = penalty.accessor<float, 2>();
      for (int32_t b = 0; b < b_; ++b) {
        if (!obs.active[b]) continue;
        const Item& it = items_[b];
        const graph::NodeId here = obs.node[b];
        for (int64_t k = 0; k < n; ++k) {
          if (it.histValid[k]) pa[b][k] = static_cast<float>(it.explored->oscillationPenalty(here, it.histNodes[k]));
        }
        for (int32_t k = 0; k < obs.numCandidates[b]; ++k) {
          const graph::NodeId cn = obs.candNode[static_cast<size_t>(b) * obs.maxCandidates + k];
          if (it.explored->historyIndex(cn) >= 0) pa[b][n + 1 + k] = static_cast<float>(it.explored->oscillationPenalty(here, cn));
        }
      }
      logits = logits - penalty.to(c_.device);
    }
    // The teacher's slot per item, and the active mask.
    torch::Tensor teacher = torch::full({b_}, kIgnore, torch::kInt64);
    torch::Tensor goalCells = torch::full({b_}, kIgnore, torch::kInt64);
    std::vector<float> activeRow(static_cast<size_t>(b_), 0.0f);
    for (int32_t b = 0; b < b_; ++b) {
      if (!obs.active[b]) continue;
      activeRow[b] = 1.0f;
      if (!items_[b].ep->hasReference()) continue;
      const int32_t ta = obs.teacherAction[b];
      teacher[b] = n + (ta == sim::kStopAction ? 0 : 1 + ta);
      goalCells[b] = items_[b].goalCell;
    }
    const torch::Tensor teacherDev = teacher.to(c_.device);
    if (train && mode_ == Mode::kTeacher) {
      il = il + torch::nn::functional::cross_entropy(
                    out.logits, teacherDev, torch::nn::functional::CrossEntropyFuncOptions().ignore_index(kIgnore).reduction(torch::kSum)) /
                    b_;
    }
    if (train && stp_) {
      target = target + torch::nn::functional::cross_entropy(
                            out.targetLogits, goalCells.to(c_.device),
                            torch::nn::functional::CrossEntropyFuncOptions().ignore_index(kIgnore).reduction(torch::kSum)) /
                            b_;
    }
    // Choose.
    torch::Tensor chosen;
    if (mode_ == Mode::kTeacher) {
      chosen = teacher.clamp_min(0);
    } else if (mode_ == Mode::kSample) {
      chosen = torch::multinomial(torch::softmax(logits.detach(), 1), 1).squeeze(1).to(torch::kCPU);
    } else {
      chosen = logits.argmax(1).to(torch::kCPU);
    }
    if (mode_ == Mode::kSample) {
      const torch::Tensor logp = torch::log_softmax(logits, 1);
      logProbs.push_back(logp.gather(1, chosen.to(c_.device).unsqueeze(1)).squeeze(1));
      entropies.push_back(-(logp.exp() * logp).sum(1));
      values.push_back(out.value);
      masks.push_back(activeRow);
      if (cfg.historyTeacherWeight > 0) {
        // History teacher (TD-STP): the allowed action whose node lies furthest along the
        // reference path; when none is on it, the one nearest the goal. Stop wins ties.
        torch::Tensor ht = torch::full({b_}, kIgnore, torch::kInt64);
        const torch::Tensor allowed = (out.logits > models::kMaskedLogit / 2).to(torch::kCPU);
        auto al = allowed.accessor<bool, 2>();
        for (int32_t b = 0; b < b_; ++b) {
          const Item& it = items_[b];
          if (!obs.active[b] || !it.ep->hasReference()) continue;
          std::vector<std::pair<int64_t, graph::NodeId>> options{{n, obs.node[b]}};  // stop first
          for (int64_t k = 0; k < n; ++k) {
            if (al[b][k]) options.emplace_back(k, it.histNodes[k]);
          }
          for (int32_t k = 0; k < obs.numCandidates[b]; ++k) {
            if (al[b][n + 1 + k]) options.emplace_back(n + 1 + k, obs.candNode[static_cast<size_t>(b) * obs.maxCandidates + k]);
          }
          ht[b] = historyTeacherTarget(options, it.ep->path,
                                       [&](graph::NodeId node) { return it.g->distanceM(node, it.ep->goal); });
        }
        history = history + torch::nn::functional::cross_entropy(
                                out.logits, ht.to(c_.device),
                                torch::nn::functional::CrossEntropyFuncOptions().ignore_index(kIgnore).reduction(torch::kSum)) /
                                b_;
      }
    }
    // Act: a slot becomes a route over the explored graph.
    auto ch = chosen.accessor<int64_t, 1>();
    std::vector<double> distBefore(static_cast<size_t>(b_), 0), ndtwBefore(static_cast<size_t>(b_), 0);
    for (int32_t b = 0; b < b_; ++b) {
      routes[b].clear();
      if (!obs.active[b]) continue;
      Item& it = items_[b];
      const graph::NodeId here = obs.node[b];
      const int64_t slot = ch[b];
      if (it.ep->hasReference()) {
        distBefore[b] = it.g->distanceM(here, it.ep->goal);
        ndtwBefore[b] = eval::scoreR2R(*it.g, it.path, it.ep->path).ndtw;
      }
      if (slot < n) {
        const graph::NodeId to = it.histNodes[slot];
        routes[b] = it.explored->route(here, to);
        it.explored->recordJumpBack(here, to);
      } else if (slot > n) {
        routes[b] = {obs.candNode[static_cast<size_t>(b) * obs.maxCandidates + (slot - n - 1)]};
      } else {
        stopped[b] = 1;
      }
      if (!routes[b].empty()) {
        // The predictor's next previous-move input: the last hop against the heading before it.
        const graph::Vec3& from = it.g->position(routes[b].size() > 1 ? routes[b][routes[b].size() - 2] : here);
        const graph::Vec3& to = it.g->position(routes[b].back());
        const double move = std::atan2(to.x - from.x, to.y - from.y);
        const double rel = move - headingIndex(obs.headingRad[b]) * kStepRad;
        it.predCos = static_cast<float>(std::cos(rel));
        it.predSin = static_cast<float>(std::sin(rel));
        it.predStart = 0;
        for (graph::NodeId hop : routes[b]) it.path.push_back(hop);
      }
    }
    std::vector<uint8_t> wasActive(obs.active.begin(), obs.active.end());
    env_->stepRoutes(routes);
    if (mode_ == Mode::kSample) {
      std::vector<float> r(static_cast<size_t>(b_), 0.0f);
      for (int32_t b = 0; b < b_; ++b) {
        const Item& it = items_[b];
        if (!wasActive[b] || !it.ep->hasReference()) continue;
        eval::RewardInput ri;
        ri.stopped = routes[b].empty();
        ri.distanceBeforeM = distBefore[b];
        ri.distanceAfterM = it.g->distanceM(it.path.back(), it.ep->goal);
        ri.ndtwBefore = ndtwBefore[b];
        ri.ndtwAfter = ri.stopped ? ndtwBefore[b] : eval::scoreR2R(*it.g, it.path, it.ep->path).ndtw;
        r[b] = static_cast<float>(eval::stepReward(ri));
      }
      rewards.push_back(r);
    }
  }
  RolloutResult res;
  double successes = 0;
  for (int32_t b = 0; b < b_; ++b) {
    res.trajectories.push_back(env_->trajectory(b));
    const Item& it = items_[b];
    if (it.ep->hasReference() && it.g->distanceM(it.path.back(), it.ep->goal) < eval::kSuccessRadiusM) ++successes;
  }
  res.success = successes / b_;
  if (!train) return res;
  torch::Tensor loss = cfg.targetWeight * target;
  res.targetLoss = target.item<double>();
  if (mode_ == Mode::kTeacher) {
    loss = loss + cfg.ilWeight * il;
    res.ilLoss = il.item<double>();
  } else {
    // A2C: discounted returns, bootstrapped from the critic where maxActions cut the episode.
    const size_t steps = rewards.size();
    std::vector<float> ret(static_cast<size_t>(b_), 0.0f);
    std::vector<uint8_t> seen(static_cast<size_t>(b_), 0);
    torch::Tensor policy = torch::zeros({}, il.options()), critic = policy.clone(), entropy = policy.clone();
    double total = 0;
    for (size_t k = steps; k-- > 0;) {
      torch::Tensor rt = torch::zeros({b_});
      torch::Tensor mk = torch::zeros({b_});
      const torch::Tensor v = values[k].detach().to(torch::kCPU);
      for (int32_t b = 0; b < b_; ++b) {
        if (masks[k][b] == 0) continue;
        if (!seen[b]) {
          seen[b] = 1;
          // The item's last decision: bootstrap from the critic when maxActions cut it.
          if (!stopped[b]) ret[b] = v[b].item<float>();
        }
        ret[b] = static_cast<float>(rewards[k][b] + cfg.gamma * ret[b]);
        rt[b] = ret[b];
        mk[b] = 1.0f;
        total += 1;
      }
      const torch::Tensor r = rt.to(c_.device), m = mk.to(c_.device);
      const torch::Tensor adv = (r - values[k].detach()) * m;
      policy = policy - (logProbs[k] * adv).sum();
      critic = critic + 0.5 * ((r - values[k]).pow(2) * m).sum();
      entropy = entropy + (entropies[k] * m).sum();
    }
    const double norm = std::max(1.0, total);
    const torch::Tensor rl = (policy + critic - cfg.entropyWeight * entropy) / norm;
    loss = loss + cfg.rlWeight * rl + cfg.historyTeacherWeight * history;
    res.rlLoss = rl.item<double>();
    res.historyLoss = history.item<double>();
  }
  res.loss = loss;
  return res;
}

// ---------------------------------------------------------------------------------------------
// Runs, checkpoints, evaluation.

std::vector<eval::Prediction> runGreedy(const Context& c, models::NavAgent& net, const SplitData& split) {
  torch::NoGradGuard noGrad;
  net->eval();
  constexpr size_t kBatch = 16;
  std::vector<eval::Prediction> preds(split.task.episodes.size());
  for (size_t first = 0; first < split.task.episodes.size(); first += kBatch) {
    std::vector<size_t> idx;
    for (size_t i = first; i < std::min(split.task.episodes.size(), first + kBatch); ++i) idx.push_back(i);
    Rollout r(c, net, split, idx, Mode::kGreedy, Rng::forItem(c.config.seed + 99, first).engine()());
    const RolloutResult res = r.run();
    for (size_t k = 0; k < idx.size(); ++k) {
      const sim::Episode& ep = split.task.episodes[idx[k]];
      preds[idx[k]] = eval::toPrediction(ep, split.task.graphs.graph(ep.scanIndex), res.trajectories[k], std::nullopt);
    }
  }
  return preds;
}

AgentScores scoreSplit(const Context& c, models::NavAgent& net, const SplitData& split) {
  const auto preds = runGreedy(c, net, split);
  const eval::EvalReport report = eval::evaluate(split.task.episodes, split.task.graphs, preds, nullptr, "agent");
  AgentScores s;
  s.split = split.task.split;
  s.episodes = static_cast<int64_t>(preds.size());
  s.summary = report.summary();
  return s;
}

struct RunConfig {
  AgentTrainConfig config;
  fs::path data;
};

RunConfig readRunConfig(const fs::path& runDir) {
  const fs::path file = runDir / "config.json";
  WINNAV_CHECK(fs::exists(file), file.string(), ": missing (train an agent with: winnav train)");
  const io::Json j = io::readJsonFile(file);
  const io::JsonWhere where(file.string());
  RunConfig r;
  r.config = AgentTrainConfig::fromJson(io::requireField(j, "train", where), file.string());
  r.data = io::asString(io::requireField(j, "data", where), where.field("data"));
  return r;
}

models::NavAgent loadModel(const Context& c, const fs::path& file) {
  torch::manual_seed(c.config.seed);
  models::NavAgent net(agentOptions(c));
  WINNAV_CHECK(fs::exists(file), file.string(), ": missing (the run has not validated yet)");
  try {
    torch::load(net, file.string());
  } catch (const c10::Error& e) {
    throw Error(file.string() + ": cannot load the agent: " + e.what_without_backtrace());
  }
  net->to(c.device);
  return net;
}

std::string progressBar(double fraction) {
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 20);
  return "[" + std::string(static_cast<size_t>(filled), '#') + std::string(static_cast<size_t>(20 - filled), ' ') + "]";
}

std::string formatScores(const AgentScores& s) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s SR %.1f SPL %.1f NE %.2f nDTW %.1f", s.split.c_str(), s.get("sr"), s.get("spl"),
                s.get("ne"), s.get("ndtw"));
  return buf;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

int64_t historyTeacherTarget(const std::vector<std::pair<int64_t, int32_t>>& options,
                             const std::vector<int32_t>& referencePath,
                             const std::function<double(int32_t)>& distanceToGoal) {
  WINNAV_CHECK(!options.empty(), "historyTeacherTarget: no allowed action");
  const auto pathIndex = [&](int32_t node) {
    for (size_t i = referencePath.size(); i-- > 0;) {
      if (referencePath[i] == node) return static_cast<int64_t>(i);
    }
    return int64_t{-1};
  };
  int64_t best = options.front().first, bestIndex = -1;
  for (const auto& [slot, node] : options) {
    const int64_t i = pathIndex(node);
    if (i > bestIndex) {
      bestIndex = i;
      best = slot;
    }
  }
  if (bestIndex >= 0) return best;
  double bestD = std::numeric_limits<double>::infinity();
  for (const auto& [slot, node] : options) {
    const double d = distanceToGoal(node);
    if (d < bestD - 1e-6) {
      bestD = d;
      best = slot;
    }
  }
  return best;
}

double AgentScores::get(const std::string& key) const {
  for (const auto& [k, v] : summary) {
    if (k == key) return v;
  }
  throw Error("agent scores: no metric '" + key + "'");
}

io::Json AgentScores::toJson() const {
  io::Json j{{"split", split}, {"episodes", episodes}};
  for (const auto& [k, v] : summary) j[k] = v;
  return j;
}

void AgentTrainConfig::validate() const {
  models::parseAgentKind(agent);
  parseMapSource(map);
  WINNAV_CHECK(profile == "small" || profile == "paper", "train: --profile must be small or paper, got '", profile, "'");
  WINNAV_CHECK(device == "cpu" || device == "cuda", "train: --device must be cpu or cuda, got '", device, "'");
  WINNAV_CHECK(iterations >= 1, "train: iterations must be >= 1, got ", iterations);
  WINNAV_CHECK(batchSize >= 1, "train: batchSize must be >= 1, got ", batchSize);
  WINNAV_CHECK(validateEvery >= 1, "train: validateEvery must be >= 1, got ", validateEvery);
  WINNAV_CHECK(maxActions >= 1 && maxActions <= 100, "train: maxActions must be in 1..100, got ", maxActions);
  WINNAV_CHECK(maxInstrTokens >= 2 && maxInstrTokens <= 512, "train: maxInstrTokens must be in 2..512, got ",
               maxInstrTokens);
  WINNAV_CHECK(lr > 0 && std::isfinite(lr), "train: lr must be > 0, got ", lr);
  WINNAV_CHECK(warmup >= 0, "train: warmup must be >= 0, got ", warmup);
  WINNAV_CHECK(weightDecay >= 0 && gradClip > 0, "train: weightDecay must be >= 0 and gradClip > 0");
  for (const auto& [name, v] : std::vector<std::pair<const char*, double>>{{"ilWeight", ilWeight},
                                                                           {"rlWeight", rlWeight},
                                                                           {"entropyWeight", entropyWeight},
                                                                           {"historyTeacherWeight", historyTeacherWeight},
                                                                           {"targetWeight", targetWeight}}) {
    WINNAV_CHECK(v >= 0 && std::isfinite(v), "train: ", name, " must be >= 0, got ", v);
  }
  WINNAV_CHECK(ilWeight > 0 || rlWeight > 0 || historyTeacherWeight > 0,
               "train: ilWeight, rlWeight and historyTeacherWeight are all 0: nothing to learn from");
  WINNAV_CHECK(gamma >= 0 && gamma <= 1, "train: gamma must be in [0, 1], got ", gamma);
  WINNAV_CHECK(dropout >= 0 && dropout < 1 && featureDropout >= 0 && featureDropout < 1,
               "train: dropout and featureDropout must be in [0, 1)");
  WINNAV_CHECK(maxTrainEpisodes >= 0 && maxEvalEpisodes >= 0, "train: maxTrainEpisodes/maxEvalEpisodes must be >= 0");
  WINNAV_CHECK(threads >= 1, "train: threads must be >= 1, got ", threads);
}

io::Json AgentTrainConfig::toJson() const {
  return io::Json{{"agent", agent},
                  {"map", map},
                  {"profile", profile},
                  {"device", device},
                  {"features", features.empty() ? "" : fs::absolute(features).string()},
                  {"locality", locality.empty() ? "" : fs::absolute(locality).string()},
                  {"vocab", vocab.empty() ? "" : fs::absolute(vocab).string()},
                  {"textWeights", textWeights.empty() ? "" : fs::absolute(textWeights).string()},
                  {"iterations", iterations},
                  {"batchSize", batchSize},
                  {"validateEvery", validateEvery},
                  {"maxActions", maxActions},
                  {"maxInstrTokens", maxInstrTokens},
                  {"lr", lr},
                  {"warmup", warmup},
                  {"weightDecay", weightDecay},
                  {"gradClip", gradClip},
                  {"ilWeight", ilWeight},
                  {"rlWeight", rlWeight},
                  {"entropyWeight", entropyWeight},
                  {"gamma", gamma},
                  {"historyTeacherWeight", historyTeacherWeight},
                  {"targetWeight", targetWeight},
                  {"dropout", dropout},
                  {"featureDropout", featureDropout},
                  {"maxTrainEpisodes", maxTrainEpisodes},
                  {"maxEvalEpisodes", maxEvalEpisodes},
                  {"seed", seed},
                  {"threads", threads}};
}

AgentTrainConfig AgentTrainConfig::fromJson(const io::Json& j, const std::string& file) {
  const io::JsonWhere where(file + ": train");
  io::asObject(j, where);
  AgentTrainConfig c;
  auto str = [&](const char* k) { return io::asString(io::requireField(j, k, where), where.field(k)); };
  auto integer = [&](const char* k) { return io::asInt(io::requireField(j, k, where), where.field(k)); };
  auto number = [&](const char* k) { return io::asFiniteNumber(io::requireField(j, k, where), where.field(k)); };
  c.agent = str("agent");
  c.map = str("map");
  c.profile = str("profile");
  c.device = str("device");
  c.features = str("features");
  c.locality = str("locality");
  c.vocab = str("vocab");
  c.textWeights = str("textWeights");
  c.iterations = static_cast<int32_t>(integer("iterations"));
  c.batchSize = static_cast<int32_t>(integer("batchSize"));
  c.validateEvery = static_cast<int32_t>(integer("validateEvery"));
  c.maxActions = static_cast<int32_t>(integer("maxActions"));
  c.maxInstrTokens = static_cast<int32_t>(integer("maxInstrTokens"));
  c.lr = number("lr");
  c.warmup = static_cast<int32_t>(integer("warmup"));
  c.weightDecay = number("weightDecay");
  c.gradClip = number("gradClip");
  c.ilWeight = number("ilWeight");
  c.rlWeight = number("rlWeight");
  c.entropyWeight = number("entropyWeight");
  c.gamma = number("gamma");
  c.historyTeacherWeight = number("historyTeacherWeight");
  c.targetWeight = number("targetWeight");
  c.dropout = number("dropout");
  c.featureDropout = number("featureDropout");
  c.maxTrainEpisodes = static_cast<int32_t>(integer("maxTrainEpisodes"));
  c.maxEvalEpisodes = static_cast<int32_t>(integer("maxEvalEpisodes"));
  c.seed = static_cast<uint64_t>(integer("seed"));
  c.threads = static_cast<int32_t>(integer("threads"));
  try {
    c.validate();
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
  return c;
}

AgentTrainReport trainAgent(const fs::path& root, const fs::path& runDir, const AgentTrainConfig& requested,
                            bool resume, const AgentProgressFn& progress) {
  const auto t0 = Clock::now();
  AgentTrainConfig config = requested;
  int32_t firstIteration = 1, bestIteration = 0;
  double bestSpl = -1;
  if (resume) {
    const AgentTrainConfig stored = readRunConfig(runDir).config;
    config = stored;
    config.iterations = std::max(stored.iterations, requested.iterations);
    const fs::path lastFile = runDir / "last.json";
    WINNAV_CHECK(fs::exists(lastFile), lastFile.string(), ": missing (nothing to resume: the run never checkpointed)");
    const io::Json last = io::readJsonFile(lastFile);
    const io::JsonWhere where(lastFile.string());
    firstIteration = static_cast<int32_t>(io::asInt(io::requireField(last, "iteration", where), where.field("iteration"))) + 1;
    bestSpl = io::asFiniteNumber(io::requireField(last, "best_spl", where), where.field("best_spl"));
    bestIteration = static_cast<int32_t>(io::asInt(io::requireField(last, "best_iteration", where), where.field("best_iteration")));
    if (config.iterations > stored.iterations) {  // an extended run: its record says how long it now trains
      io::Json j = io::readJsonFile(runDir / "config.json");
      j["train"]["iterations"] = config.iterations;
      atomicWriteText(runDir / "config.json", j.dump(1) + "\n");
    }
  }
  detail::setThreads(config.threads);
  Context c = loadContext(root, config, progress);
  const SplitData train = loadSplit(c, "train", config.maxTrainEpisodes);
  const SplitData valSeen = loadSplit(c, "val_seen", config.maxEvalEpisodes);
  const SplitData valUnseen = loadSplit(c, "val_unseen", config.maxEvalEpisodes);

  fs::create_directories(runDir);
  torch::manual_seed(config.seed);  // initial weights (a resume overwrites them)
  models::NavAgent net(agentOptions(c));
  if (!config.textWeights.empty()) net->textEncoder()->loadNamedWeights(config.textWeights);
  net->to(c.device);
  torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(config.lr).weight_decay(config.weightDecay));
  if (resume) {
    try {
      torch::load(net, (runDir / "last.pt").string());
      torch::load(optimizer, (runDir / "last.optim.pt").string());
    } catch (const c10::Error& e) {
      throw Error((runDir / "last.pt").string() + ": cannot load the checkpoint: " + e.what_without_backtrace());
    }
  } else {
    io::Json j{{"train", config.toJson()},
               {"data", fs::absolute(root).string()},
               {"feature_dim", c.store->dim()},
               {"selection", kSelectionRule}};
    atomicWriteText(runDir / "config.json", j.dump(1) + "\n");
    std::ofstream(runDir / "log.jsonl", std::ios::trunc);
  }
  int64_t params = 0;
  for (const auto& p : net->parameters()) params += p.numel();
  if (progress) {
    progress("agent " + config.agent + (models::usesLocality(c.kind) ? " (map " + config.map + ")" : "") + ", profile " +
             config.profile + ": " + std::to_string(params) + " parameters; " + std::to_string(train.task.episodes.size()) +
             " train / " + std::to_string(valSeen.task.episodes.size()) + " val_seen / " +
             std::to_string(valUnseen.task.episodes.size()) + " val_unseen instructions");
  }
  const size_t numTrain = train.task.episodes.size();
  const auto batchFor = [&](int32_t iteration) {
    // Iteration i takes the next batchSize instructions of a per-epoch seeded permutation.
    std::vector<size_t> out;
    const size_t first = static_cast<size_t>(iteration - 1) * static_cast<size_t>(config.batchSize);
    for (size_t k = first; k < first + static_cast<size_t>(config.batchSize); ++k) {
      const size_t epoch = k / numTrain;
      std::vector<size_t> order(numTrain);
      std::iota(order.begin(), order.end(), 0);
      Rng rng = Rng::forItem(config.seed * 7 + 3, epoch);
      std::shuffle(order.begin(), order.end(), rng.engine());
      out.push_back(order[k % numTrain]);
    }
    return out;
  };
  double lossSum = 0, successSum = 0;
  int32_t window = 0;
  auto tWindow = Clock::now();
  for (int32_t it = firstIteration; it <= config.iterations; ++it) {
    torch::manual_seed(config.seed * 1000003ull + static_cast<uint64_t>(it));
    const std::vector<size_t> batch = batchFor(it);
    net->train();
    const double lrNow = config.warmup > 0 ? config.lr * std::min(1.0, static_cast<double>(it) / config.warmup) : config.lr;
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lrNow);
    optimizer.zero_grad();
    double loss = 0, success = 0;
    if (config.ilWeight > 0) {
      Rollout r(c, net, train, batch, Mode::kTeacher, Rng::forItem(config.seed + 1, static_cast<uint64_t>(it)).engine()());
      RolloutResult res = r.run();
      res.loss.backward();
      loss += res.loss.item<double>();
    }
    if (config.rlWeight > 0 || config.ilWeight == 0) {
      Rollout r(c, net, train, batch, Mode::kSample, Rng::forItem(config.seed + 2, static_cast<uint64_t>(it)).engine()());
      RolloutResult res = r.run();
      res.loss.backward();
      loss += res.loss.item<double>();
      success = res.success;
    }
    torch::nn::utils::clip_grad_norm_(net->parameters(), config.gradClip);
    optimizer.step();
    lossSum += loss;
    successSum += success;
    ++window;
    const int32_t tick = std::max(1, config.validateEvery / 5);
    if (progress && (it % tick == 0 || it == config.iterations)) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s iter %d/%d  loss %.3f  train SR %s  %.2f it/s",
                    progressBar(static_cast<double>(it) / config.iterations).c_str(), it, config.iterations,
                    lossSum / window,
                    (config.rlWeight > 0 || config.ilWeight == 0) ? (std::to_string(static_cast<int>(100 * successSum / window)) + "%").c_str()
                                        : "(teacher forcing only)",
                    window / std::max(1e-9, secondsSince(tWindow)));
      progress(buf);
    }
    if (it % config.validateEvery == 0 || it == config.iterations) {
      const AgentScores seen = scoreSplit(c, net, valSeen);
      const AgentScores unseen = scoreSplit(c, net, valUnseen);
      const double spl = unseen.get("spl");
      const bool better = spl > bestSpl;
      if (better) {
        bestSpl = spl;
        bestIteration = it;
        atomicTorchSave(net, runDir / "best.pt");
      }
      io::Json line{{"iteration", it},
                    {"loss", lossSum / std::max(1, window)},
                    {"train_sr", 100 * successSum / std::max(1, window)},
                    {"val_seen", seen.toJson()},
                    {"val_unseen", unseen.toJson()},
                    {"best", better},
                    {"seconds", secondsSince(t0)}};
      {
        std::ofstream log(runDir / "log.jsonl", std::ios::app);
        log << line.dump() << "\n";
      }
      atomicTorchSave(net, runDir / "last.pt");
      atomicTorchSave(optimizer, runDir / "last.optim.pt");
      atomicWriteText(runDir / "last.json",
                      io::Json{{"iteration", it}, {"best_spl", bestSpl}, {"best_iteration", bestIteration},
                               {"rng", {{"seed", config.seed}, {"next_iteration", it + 1}}}}
                              .dump() +
                          "\n");
      if (progress) progress("  validation @" + std::to_string(it) + ": " + formatScores(seen) + " | " +
                             formatScores(unseen) + (better ? "  (best)" : ""));
      lossSum = successSum = 0;
      window = 0;
      tWindow = Clock::now();
    }
  }
  AgentTrainReport report;
  report.config = config;
  report.bestIteration = bestIteration;
  models::NavAgent best = loadModel(c, runDir / "best.pt");
  report.valSeen = scoreSplit(c, best, valSeen);
  report.valUnseen = scoreSplit(c, best, valUnseen);
  report.seconds = secondsSince(t0);
  atomicWriteText(runDir / "report.json", io::Json{{"best_iteration", report.bestIteration},
                                                   {"val_seen", report.valSeen.toJson()},
                                                   {"val_unseen", report.valUnseen.toJson()},
                                                   {"seconds", report.seconds}}
                                                  .dump(1) +
                                              "\n");
  return report;
}

namespace {

// A finished run, ready to navigate `split` (with `map` overriding its map source when given).
struct LoadedRun {
  Context context;
  SplitData data;
  models::NavAgent net{nullptr};
};

LoadedRun loadRun(const fs::path& root, const fs::path& runDir, const std::string& split, const std::string& map) {
  RunConfig run = readRunConfig(runDir);
  if (!map.empty()) run.config.map = map;
  detail::setThreads(run.config.threads);
  LoadedRun r{loadContext(root, run.config, {}), {}, nullptr};
  r.data = loadSplit(r.context, split, 0);
  r.net = loadModel(r.context, runDir / "best.pt");
  return r;
}

}  // namespace

std::vector<eval::Prediction> runTrainedAgent(const fs::path& root, const fs::path& runDir, const std::string& split,
                                              const std::string& map) {
  LoadedRun r = loadRun(root, runDir, split, map);
  return runGreedy(r.context, r.net, r.data);
}

AgentScores scoreTrainedAgent(const fs::path& root, const fs::path& runDir, const std::string& split,
                              const std::string& map) {
  LoadedRun r = loadRun(root, runDir, split, map);
  return scoreSplit(r.context, r.net, r.data);
}

std::vector<AgentBenchRow> benchAgents(const std::string& profile, int64_t featureDim, int32_t threads) {
  WINNAV_CHECK(profile == "small" || profile == "paper", "bench agent: --profile must be small or paper");
  detail::setThreads(threads);
  constexpr int64_t kTokens = 60, kCands = 5, kSteps = 6;
  std::vector<AgentBenchRow> rows;
  for (models::AgentKind kind : {models::AgentKind::kVlnBert, models::AgentKind::kWinVlnBert, models::AgentKind::kTdStp,
                                 models::AgentKind::kWinStp}) {
    torch::manual_seed(0);
    models::NavAgentOptions o = profile == "paper" ? models::NavAgentOptions::paper(kind, featureDim)
                                                   : models::NavAgentOptions::small(kind, featureDim);
    models::NavAgent net(o);
    AgentBenchRow row;
    row.agent = models::agentKindName(kind);
    for (const auto& p : net->parameters()) row.parameters += p.numel();
    auto input = [&](int64_t b, int64_t t) {
      models::NavStepInput in;
      const int64_t obsLen = 1 + kCands + kViews;
      in.obsFeat = torch::rand({b, obsLen, featureDim});
      in.obsAngle = torch::rand({b, obsLen, 4});
      in.obsType = torch::randint(0, 3, {b, obsLen}, torch::kInt64);
      in.obsPos = torch::randn({b, obsLen, 3});
      in.obsMask = torch::ones({b, obsLen}, torch::kBool);
      in.obsAction = torch::zeros({b, obsLen}, torch::kBool);
      in.obsAction.narrow(1, 0, 1 + kCands).fill_(true);
      in.histFeat = torch::rand({b, featureDim});
      in.histAngle = torch::rand({b, 4});
      in.histPos = torch::randn({b, 3});
      in.step = torch::full({b}, t, torch::kInt64);
      in.histValid = torch::ones({b, t + 1}, torch::kBool);
      in.histAdjacency = torch::ones({b, t + 1, t + 1}, torch::kBool);
      in.histAction = torch::ones({b, t + 1}, torch::kBool);
      in.sceneMap = torch::rand({b, o.sceneCells(), o.sceneMapDim()});
      in.viewRoom = torch::rand({b, obsLen, o.viewRoomDim()});
      in.roomPrior = torch::rand({b, obsLen});
      in.histPrior = torch::rand({b, t + 1});
      return in;
    };
    auto episode = [&](int64_t b, bool grad) {
      const torch::Tensor ids = torch::randint(1000, 2000, {b, kTokens}, torch::kInt64);
      models::NavState s = net->start(ids, torch::ones({b, kTokens}, torch::kBool));
      torch::Tensor loss = torch::zeros({});
      for (int64_t t = 0; t < kSteps; ++t) {
        const models::NavStepOutput out = net->step(input(b, t), s);
        if (grad) loss = loss + torch::nn::functional::cross_entropy(out.logits, torch::zeros({b}, torch::kInt64));
      }
      return loss;
    };
    {
      torch::NoGradGuard noGrad;
      net->eval();
      episode(1, false);  // warm-up
      const auto t0 = Clock::now();
      constexpr int kEpisodes = 5;
      for (int k = 0; k < kEpisodes; ++k) episode(1, false);
      row.stepMs = 1000.0 * secondsSince(t0) / (kEpisodes * kSteps);
    }
    net->train();
    torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(1e-4));
    auto trainStep = [&] {
      opt.zero_grad();
      episode(8, true).backward();
      opt.step();
    };
    trainStep();
    const auto t0 = Clock::now();
    constexpr int kBatches = 3;
    for (int k = 0; k < kBatches; ++k) trainStep();
    row.trainEpisodesPerS = 8.0 * kBatches / secondsSince(t0);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace winnav::train
