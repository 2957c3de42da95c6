#include "winnav/train/LocalityTrainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "LocalityData.h"
#include "LocalityRun.h"
#include "LocalityScoring.h"
#include "RunFolder.h"
#include "winnav/core/Error.h"
#include "winnav/core/ProgressBar.h"
#include "winnav/core/Timer.h"
#include "winnav/core/ViewGrid.h"
#include "winnav/knowledge/LocalityMapTable.h"
#include "winnav/models/LocalityPredictor.h"
#include "winnav/train/Threads.h"
#include "winnav/viz/LocalityMapDrawing.h"

namespace winnav::train {
namespace fs = std::filesystem;
using namespace detail;

namespace {

io::Json metricsJson(const LocalityMetrics& m) {
  return io::Json{{"accuracy", m.accuracy}, {"hidden_accuracy", m.hiddenAccuracy}, {"miou", m.meanIoU},
                  {"cells", m.cells}, {"hidden_cells", m.hiddenCells}};
}

io::Json ringsJson(const std::vector<LocalityRing>& rings) {
  io::Json out = io::Json::array();
  for (const LocalityRing& r : rings) {
    out.push_back(io::Json{{"ring", r.ring},
                           {"slots", r.slots},
                           {"known_share", r.knownShare()},
                           {"predictor", metricsJson(r.predictor)},
                           {"prior_only", metricsJson(r.priorOnly)},
                           {"visible_only", metricsJson(r.visibleOnly)}});
  }
  return out;
}


}  // namespace

io::Json LocalityEvalReport::toJson() const {
  return io::Json{{"split", split},
                  {"trajectories", trajectories},
                  {"steps", steps},
                  {"predictor", metricsJson(predictor)},
                  {"prior_only", metricsJson(priorOnly)},
                  {"visible_only", metricsJson(visibleOnly)},
                  {"prior_only_true_room", metricsJson(priorTrueRoom)},
                  {"by_ring", ringsJson(byRing)}};
}


LocalityEvalReport trainLocalityPredictor(const fs::path& root, const fs::path& featuresFile, const fs::path& runDir,
                                          const LocalityTrainConfig& requested, bool resume,
                                          const LocalityProgressFn& progress) {
  const RunFolder folder(runDir);
  LocalityTrainConfig config = requested;
  fs::path features = featuresFile;
  int32_t firstEpoch = 1;
  double bestIoU = -1;
  int32_t badEpochs = 0;
  if (resume) {
    const LocalityRunConfig run = readLocalityRun(runDir);
    config = run.config;
    config.epochs = std::max(run.config.epochs, requested.epochs);  // a resume may extend the run
    if (features.empty()) features = run.features;
    const io::Json last = folder.readLast();
    const io::JsonWhere where(folder.file("last.json").string());
    const int64_t epoch = io::asInt(io::requireField(last, "epoch", where), where.field("epoch"));
    WINNAV_CHECK(epoch >= 1 && epoch <= run.config.epochs, where.field("epoch").str(), ": ", epoch,
                 " is not an epoch of this run (1..", run.config.epochs, ", config.json)");
    const int64_t bad = io::asInt(io::requireField(last, "bad_epochs", where), where.field("bad_epochs"));
    WINNAV_CHECK(bad >= 0 && bad <= epoch, where.field("bad_epochs").str(), ": ", bad, " is not in 0..", epoch);
    firstEpoch = static_cast<int32_t>(epoch) + 1;
    badEpochs = static_cast<int32_t>(bad);
    bestIoU = io::asFiniteNumber(io::requireField(last, "best_miou", where), where.field("best_miou"));
    folder.rewindLog("epoch", epoch);
  }
  config.validate();
  setTorchThreads(config.threads);
  LocalityWorld w = loadLocalityWorld(root, features, mapConfigOf(config), progress);
  const PathSplit train = loadPathSplit(w, "train", config.maxTrainPaths);
  const PathSplit val = loadPathSplit(w, "val_unseen", config.maxEvalPaths);
  const Prior prior = buildPrior(root, w, train);
  const std::vector<Trajectory> valTrajectories = makeTrajectories(w, val, 2, 0.0, config.seed + 7919, false);

  torch::manual_seed(config.seed);  // the initial weights (a resume overwrites them)
  models::LocalityPredictor net(localityPredictorOptions(config, w.data.dim));
  torch::optim::AdamW optimizer(net->parameters(),
                                torch::optim::AdamWOptions(config.lr).weight_decay(config.weightDecay));
  if (resume) {
    folder.loadLast(net, optimizer);
  } else {
    if (!config.init.empty()) {
      loadInitialWeights(*net, config.init, "predictor",
                         "a predictor of the same grid, sizes and feature dimension, D=" + std::to_string(w.data.dim));
    }
    folder.start(io::Json{{"train", config.toJson()},
                          {"features", fs::absolute(features).string()},
                          {"feature_dim", w.data.dim},
                          {"data", fs::absolute(root).string()}});
  }
  if (progress) {
    progress("locality predictor: " + std::to_string(train.paths.size()) + " train paths, " +
             std::to_string(val.paths.size()) + " val_unseen paths, " + std::to_string(w.data.keys.size()) +
             " viewpoints, features D=" + std::to_string(w.data.dim) + ", grid " + std::to_string(config.grid) +
             " x " + std::to_string(config.cellM) + " m");
  }
  LocalityEvalReport best;
  if (resume && fs::exists(folder.file("best.pt"))) {
    models::LocalityPredictor bestNet(localityPredictorOptions(config, w.data.dim));
    folder.loadModel(bestNet, "best.pt", "model", "the run has not finished an epoch");
    best = evaluatePredictor(bestNet, w, prior, valTrajectories, "val_unseen");
  }
  for (int32_t epoch = firstEpoch; epoch <= config.epochs && badEpochs < config.patience; ++epoch) {
    const Timer epochTime;
    torch::manual_seed(config.seed * 1000003ull + static_cast<uint64_t>(epoch));
    const std::vector<Trajectory> trajectories =
        makeTrajectories(w, train, config.headingsPerPath, config.perturbProb, config.seed * 31 + epoch, true);
    const auto list = trajectoryBatches(trajectories, config.batchSize, config.seed * 17 + epoch, true);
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
        progress("epoch " + std::to_string(epoch) + "/" + std::to_string(config.epochs) + " " +
                 progressBar(static_cast<double>(bi + 1) / static_cast<double>(list.size())) + " loss " +
                 std::to_string(lossSum / lossSteps).substr(0, 6) + "  " +
                 etaText(epochTime.seconds(), static_cast<int64_t>(bi + 1),
                         static_cast<int64_t>(list.size() - bi - 1)) + " (epoch)");
      }
    }
    const LocalityEvalReport report = evaluatePredictor(net, w, prior, valTrajectories, "val_unseen");
    const bool better = report.predictor.meanIoU > bestIoU;
    if (better) {
      bestIoU = report.predictor.meanIoU;
      badEpochs = 0;
      best = report;
      folder.saveBest(net);
    } else {
      ++badEpochs;
    }
    folder.saveLast(net, optimizer, io::Json{{"epoch", epoch}, {"best_miou", bestIoU}, {"bad_epochs", badEpochs}}, epoch);
    const double seconds = epochTime.seconds();
    folder.appendLog(io::Json{{"epoch", epoch},
                              {"train_loss", lossSum / std::max(1.0, lossSteps)},
                              {"seconds", seconds},
                              {"val_unseen", report.toJson()},
                              {"best", better}});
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
                                             const fs::path& featuresOverride,
                                             std::optional<knowledge::LabelRule> labels) {
  const LocalityRunConfig run = readLocalityRun(runDir);
  setTorchThreads(run.config.threads);
  knowledge::LocalityMapConfig maps = mapConfigOf(run.config);
  if (labels) maps.labels = *labels;
  LocalityWorld w = loadLocalityWorld(root, featuresOverride.empty() ? run.features : featuresOverride, maps, {});
  WINNAV_CHECK(w.data.dim == run.dim, "features D=", w.data.dim, " but the run was trained on D=", run.dim);
  const PathSplit train = loadPathSplit(w, "train", run.config.maxTrainPaths);
  const PathSplit s = loadPathSplit(w, split, run.config.maxEvalPaths);
  const Prior prior = buildPrior(root, w, train);
  models::LocalityPredictor net = loadBestPredictor(runDir, run);
  std::vector<int32_t> pathOf;
  const std::vector<Trajectory> trajectories = makeTrajectories(w, s, 2, 0.0, run.config.seed + 7919, false, &pathOf);
  LocalityEvalReport r = evaluatePredictor(net, w, prior, trajectories, split, pathOf);
  r.byPath.resize(s.paths.size());  // a path whose every trajectory was empty keeps zero counts
  for (size_t p = 0; p < s.paths.size(); ++p) {
    r.byPath[p].ids = s.ids[p];
    r.byPath[p].scan = w.graphs.graph(s.scanOfPath[p]).scan();
  }
  r.labels = maps.labels;
  return r;
}


void showLocalityPrediction(const fs::path& root, const fs::path& runDir, const std::string& scan,
                            const std::string& viewpoint, double headingRad, const fs::path& png,
                            const fs::path& featuresOverride) {
  const LocalityRunConfig run = readLocalityRun(runDir);
  const fs::path featuresFile = featuresOverride.empty() ? run.features : featuresOverride;
  const auto store = features::loadStore(featuresFile);
  const std::string key = features::featureKey(scan, viewpoint);
  WINNAV_CHECK(store->contains(key), featuresFile.string(), ": no features for scan '", scan, "' viewpoint '",
               viewpoint, "'");
  WINNAV_CHECK(store->dim() == run.dim, featuresFile.string(), ": D=", store->dim(), " but the run used D=", run.dim);
  features::requireDepth(store->depthM(key) != nullptr ? 1 : 0, featuresFile.string());
  models::LocalityPredictor net = loadBestPredictor(runDir, run);
  torch::NoGradGuard noGrad;
  const int32_t h = headingStep(headingRad);
  torch::Tensor f = torch::from_blob(const_cast<float*>(store->features(key)) + kHorizonFirstView * run.dim,
                                     {1, kHeadingCount, run.dim})
                        .clone();
  torch::Tensor d = torch::zeros({1, kHeadingCount});
  if (const float* dep = store->depthM(key)) {
    std::copy_n(dep + kHorizonFirstView, kHeadingCount, d.data_ptr<float>());
  }
  models::LocalityState state = net->initialState(1);
  const models::LocalityStep out =
      net->step(f, d, torch::full({1}, static_cast<float>(h * kViewIncrementRad)), torch::tensor({{0.f, 0.f, 1.f}}), state);
  const torch::Tensor p = out.logits.argmax(2).contiguous();
  const int64_t cells = static_cast<int64_t>(run.config.grid) * run.config.grid;
  std::vector<int8_t> predicted(cells);
  for (int64_t c = 0; c < cells; ++c) {
    const int64_t k = p.data_ptr<int64_t>()[c];
    predicted[c] = k == kNoneClass ? knowledge::kCellNone : static_cast<int8_t>(k);
  }
  const knowledge::LocalityMapConfig mc = mapConfigOf(run.config);
  const knowledge::LocalityMapTable table = knowledge::LocalityMapTable::build(root, mc, {}, {scan});
  WINNAV_CHECK(table.contains(key), root.string(), ": no locality map for ", key);
  const int8_t* gt = table.map(key, h);
  const fs::path gtPng = png.string() + ".truth.png";
  const std::string where = scan + " / " + viewpoint.substr(0, 8) + "  " + viz::headingCaption(h * M_PI / 6);
  viz::drawLocalityMap(std::vector<int8_t>(gt, gt + cells), mc, "ground truth: " + where, gtPng);
  viz::drawLocalityMap(predicted, mc, "predicted (first step): " + where, png, gtPng);
  std::error_code ec;
  fs::remove(gtPng, ec);
}


}  // namespace winnav::train
