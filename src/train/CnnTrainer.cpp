#include "winnav/train/CnnTrainer.h"

#include "winnav/train/Threads.h"
#include "CnnViews.h"
#include "ModelIo.h"
#include "RunFolder.h"

#include <torch/nn/functional/loss.h>
#include <torch/optim/adamw.h>
#include <torch/serialize.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/core/ProgressBar.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/core/Timer.h"
#include "winnav/io/ConfigJson.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/JsonReader.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/models/ViewCnn.h"
#include "winnav/viz/Curves.h"
#include "winnav/world/Renderer.h"

namespace winnav::train {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using cnn::batchInput;
using cnn::centreMedianDepth;
using cnn::horizonViews;
using cnn::HouseViews;
using cnn::loadHouseViews;
using cnn::loadSplit;
using cnn::packView;
using cnn::renderViews;
using cnn::splitScans;
using cnn::ViewSet;

void CnnTrainConfig::validate() const { validateFields(*this, "cnn config"); }

namespace {

models::ViewCnnOptions optionsOf(const CnnTrainConfig& c) {
  return models::ViewCnnOptions{}
      .inChannels(4)
      .featureDim(c.featureDim)
      .numRoomTypes(kNumRoomTypes)
      .numObjectClasses(kNumObjectCategories)
      .width(c.width)
      .numBlocks(c.numBlocks)
      .stemStride(c.stemStride)
      .dropout(c.dropout);
}

Json optionsJson(const models::ViewCnnOptions& o) {
  return {{"inChannels", o.inChannels()},   {"featureDim", o.featureDim()},
          {"numRoomTypes", o.numRoomTypes()}, {"numObjectClasses", o.numObjectClasses()},
          {"width", o.width()},             {"numBlocks", o.numBlocks()},
          {"stemStride", o.stemStride()},   {"dropout", o.dropout()}};
}

// A saved model: the module in eval mode and the image size it was trained at.
struct LoadedModel {
  models::ViewCnn net{nullptr};
  int32_t imageWidth = 0, imageHeight = 0;
};

LoadedModel loadModel(const fs::path& modelPath) {
  const fs::path sidecar = modelPath.string() + ".json";
  WINNAV_CHECK(std::filesystem::exists(sidecar), sidecar.string(), ": cannot open the model's sidecar");
  const Json doc = io::readJsonFile(sidecar);
  try {
    const Json& o = doc.at("options");
    const Json& c = doc.at("config");
    LoadedModel m;
    m.net = models::ViewCnn(models::ViewCnnOptions{}
                                .inChannels(o.at("inChannels").get<int64_t>())
                                .featureDim(o.at("featureDim").get<int64_t>())
                                .numRoomTypes(o.at("numRoomTypes").get<int64_t>())
                                .numObjectClasses(o.at("numObjectClasses").get<int64_t>())
                                .width(o.at("width").get<int64_t>())
                                .numBlocks(o.at("numBlocks").get<int64_t>())
                                .stemStride(o.at("stemStride").get<int64_t>())
                                .dropout(o.at("dropout").get<double>()));
    m.imageWidth = c.at("imageWidth").get<int32_t>();
    m.imageHeight = c.at("imageHeight").get<int32_t>();
    WINNAV_CHECK(m.imageWidth >= 4 && m.imageWidth <= 1024 && m.imageHeight >= 4 && m.imageHeight <= 1024,
                 sidecar.string(), ": config: imageWidth/imageHeight must be 4..1024, got ", m.imageWidth, "x",
                 m.imageHeight);
    WINNAV_CHECK(m.net->options().inChannels() == 4 &&
                     m.net->options().numRoomTypes() == kNumRoomTypes &&
                     m.net->options().numObjectClasses() == kNumObjectCategories,
                 sidecar.string(), ": options: not a 4-channel, 30-room, 42-object ViewCnn");
    WINNAV_CHECK(fs::exists(modelPath), modelPath.string(), ": model file is missing");
    try {
      torch::load(m.net, modelPath.string());
    } catch (const c10::Error& e) {
      fail(modelPath.string(), ": cannot load the model: ", e.what_without_backtrace());
    }
    m.net->eval();
    return m;
  } catch (const Json::exception& e) {
    fail(sidecar.string(), ": ", e.what());
  } catch (const c10::Error& e) {
    fail(sidecar.string(), ": options: ", e.what_without_backtrace());
  }
}

// Average precision of one class: mean of the precision at each positive, by descending score.
double averagePrecision(const std::vector<float>& scores, const std::vector<uint8_t>& positive) {
  std::vector<size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  double hits = 0, sum = 0;
  for (size_t r = 0; r < order.size(); ++r) {
    if (positive[order[r]]) {
      hits += 1;
      sum += hits / static_cast<double>(r + 1);
    }
  }
  return hits > 0 ? sum / hits : 0.0;
}

CnnEvalReport evaluateSet(models::ViewCnn& net, const ViewSet& set, int64_t batch) {
  CnnEvalReport report;
  report.views = set.size;
  report.panoramas = static_cast<int64_t>(set.panoramaRoom.size());
  if (set.size == 0) return report;
  net->eval();
  torch::NoGradGuard noGrad;
  std::vector<torch::Tensor> probs, objectScores;
  for (int64_t b = 0; b < set.size; b += batch) {
    const torch::Tensor index = torch::arange(b, std::min(set.size, b + batch), torch::kInt64);
    const models::ViewCnnOutput out = net->forward(batchInput(set, index));
    probs.push_back(torch::softmax(out.roomLogits, 1));
    objectScores.push_back(torch::sigmoid(out.objectLogits));
  }
  const torch::Tensor prob = torch::cat(probs).contiguous();
  const torch::Tensor score = torch::cat(objectScores).contiguous();
  const torch::Tensor predicted = prob.argmax(1).contiguous();
  const int64_t* pred = predicted.data_ptr<int64_t>();
  int64_t labelled = 0, correct = 0;
  std::array<int64_t, kNumRoomTypes> counts{};
  for (int64_t n = 0; n < set.size; ++n) {
    if (set.room[n] < 0) continue;
    ++labelled;
    ++counts[set.room[n]];
    correct += pred[n] == set.room[n];
  }
  if (labelled > 0) {
    report.viewRoomAccuracy = static_cast<double>(correct) / static_cast<double>(labelled);
    report.viewRoomMajorityRate =
        static_cast<double>(*std::max_element(counts.begin(), counts.end())) /
                                  static_cast<double>(labelled);
  }
  // Panoramas: mean softmax over each panorama's views. (Measured on the default world:
  // 84.7 % against 83.9 % for a product of probabilities and 84.5 % for confidence weights.)
  const int64_t numPanoramas = report.panoramas;
  const torch::Tensor panoIndex =
      torch::from_blob(const_cast<int64_t*>(set.panorama.data()), {set.size}, torch::kInt64);
  const torch::Tensor panoSum =
      torch::zeros({numPanoramas, prob.size(1)}).index_add_(0, panoIndex, prob);
  const torch::Tensor panoPred = panoSum.argmax(1).contiguous();
  int64_t panoLabelled = 0, panoCorrect = 0;
  for (int64_t p = 0; p < numPanoramas; ++p) {
    if (set.panoramaRoom[p] < 0) continue;
    ++panoLabelled;
    panoCorrect += panoPred.data_ptr<int64_t>()[p] == set.panoramaRoom[p];
  }
  if (panoLabelled > 0) {
    report.panoramaRoomAccuracy =
        static_cast<double>(panoCorrect) / static_cast<double>(panoLabelled);
  }
  // Object mAP over classes with at least one positive view.
  const float* s = score.data_ptr<float>();
  double apSum = 0;
  int32_t present = 0;
  std::vector<float> classScores(set.size);
  std::vector<uint8_t> classPositive(set.size);
  for (int32_t c = 0; c < kNumObjectCategories; ++c) {
    bool any = false;
    for (int64_t n = 0; n < set.size; ++n) {
      classScores[n] = s[n * kNumObjectCategories + c];
      classPositive[n] = set.objects[static_cast<size_t>(n) * kNumObjectCategories + c] > 0.5f;
      any = any || classPositive[n];
    }
    if (!any) continue;
    apSum += averagePrecision(classScores, classPositive);
    ++present;
  }
  if (present > 0) report.objectMap = apSum / present;
  return report;
}

void writeCurvePng(const std::vector<double>& loss, const std::vector<double>& accuracy,
                   const fs::path& file) {
  viz::drawCurves({"train loss", loss, {20, 80, 200}},
                  {"val_unseen view room accuracy", accuracy, {200, 30, 30}, 1.0}, "epoch", file);
}

std::string bar(double fraction) {
  return progressBar(fraction) + " " + std::to_string(static_cast<int>(std::lround(100 * fraction))) + "%";
}


}  // namespace

CnnEvalReport trainViewCnn(const fs::path& root, const CnnTrainConfig& config,
                           const fs::path& modelOut, const ProgressFn& progress) {
  config.validate();
  const Timer timer;
  auto seconds = [&] { return timer.seconds(); };
  setTorchThreads(config.threads);
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const io::RoomLabels labels = io::loadRoomLabels(paths.roomLabels());
  const std::vector<HouseViews> trainHouses = loadSplit(paths, labels, "train", config.maxTrainHouses);
  const std::vector<HouseViews> valHouses = loadSplit(paths, labels, "val_unseen", 0);
  const ViewSet train = renderViews(trainHouses, horizonViews(config.viewsPerViewpoint),
                                    config.imageWidth, config.imageHeight, true, config.threads,
                                    progress, "train");
  const ViewSet val = renderViews(valHouses, horizonViews(12), config.imageWidth,
                                  config.imageHeight, true, config.threads, progress, "val_unseen");
  // Views looking at nothing labelled (camera outside every room) do not train the room head.
  std::vector<int64_t> usable;
  for (int64_t n = 0; n < train.size; ++n) {
    if (train.room[n] >= 0) usable.push_back(n);
  }
  WINNAV_CHECK(!usable.empty(), root.string(), ": no labelled train views to learn from");
  if (progress) {
    char line[160];
    std::snprintf(line, sizeof line, "rendered %lld train and %lld val_unseen views in %.1f s",
                  static_cast<long long>(train.size), static_cast<long long>(val.size), seconds());
    progress(line);
  }

  torch::manual_seed(config.seed);
  models::ViewCnn net(optionsOf(config));
  torch::optim::AdamW optimizer(
      net->parameters(), torch::optim::AdamWOptions(config.lr).weight_decay(config.weightDecay));
  const torch::Tensor usableIndex =
      torch::from_blob(usable.data(), {static_cast<int64_t>(usable.size())}, torch::kInt64).clone();
  const torch::Tensor roomAll = torch::from_blob(const_cast<int64_t*>(train.room.data()),
                                                 {train.size}, torch::kInt64);
  const torch::Tensor objectAll = torch::from_blob(const_cast<float*>(train.objects.data()),
                                                   {train.size, kNumObjectCategories}, torch::kFloat32);
  const int64_t numUsable = usableIndex.size(0);
  const int64_t batchesPerEpoch = (numUsable + config.batchSize - 1) / config.batchSize;
  const int64_t totalSteps = batchesPerEpoch * config.epochs;
  int64_t step = 0;
  const Timer stepTime;  // for the ETA: the steps so far, evaluations included
  std::vector<double> curveLoss, curveAccuracy;
  CnnEvalReport report;
  for (int32_t epoch = 1; epoch <= config.epochs; ++epoch) {
    net->train();
    const torch::Tensor order = usableIndex.index_select(0, torch::randperm(numUsable));
    double lossSum = 0;
    int64_t lastTenth = -1;
    for (int64_t b = 0; b < batchesPerEpoch; ++b, ++step) {
      // Cosine decay from lr to 5 % of it over the whole run.
      const double lr = config.lr * (0.05 + 0.95 * 0.5 * (1 + std::cos(kPi * static_cast<double>(step) /
                                                                static_cast<double>(totalSteps))));
      for (auto& group : optimizer.param_groups()) {
        static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
      }
      const int64_t lo = b * config.batchSize, hi = std::min(numUsable, lo + config.batchSize);
      const torch::Tensor index = order.slice(0, lo, hi);
      torch::Tensor x = batchInput(train, index);
      if (config.flipAugment) {
        const torch::Tensor flip = torch::rand({x.size(0), 1, 1, 1}) < 0.5;
        x = torch::where(flip, x.flip({3}), x);
      }
      const models::ViewCnnOutput out = net->forward(x);
      const torch::Tensor loss =
          torch::nn::functional::cross_entropy(out.roomLogits, roomAll.index_select(0, index)) +
          torch::nn::functional::binary_cross_entropy_with_logits(
              out.objectLogits, objectAll.index_select(0, index));
      optimizer.zero_grad();
      loss.backward();
      optimizer.step();
      lossSum += loss.item<double>();
      const int64_t tenth = (20 * (b + 1)) / batchesPerEpoch;
      if (progress && tenth != lastTenth) {
        lastTenth = tenth;
        progress("epoch " + std::to_string(epoch) + "/" + std::to_string(config.epochs) + " " +
                 bar(static_cast<double>(b + 1) / static_cast<double>(batchesPerEpoch)) + "  " +
                 etaText(stepTime.seconds(), step + 1, totalSteps - step - 1));
      }
    }
    const double meanLoss = lossSum / static_cast<double>(batchesPerEpoch);
    report = evaluateSet(net, val, 256);
    curveLoss.push_back(meanLoss);
    curveAccuracy.push_back(report.viewRoomAccuracy);
    if (progress) {
      char line[200];
      std::snprintf(line, sizeof line,
                    "epoch %d/%d: train loss %.4f, val_unseen view accuracy %.4f, panorama "
                    "accuracy %.4f (%.1f s)",
                    epoch, config.epochs, meanLoss, report.viewRoomAccuracy,
                    report.panoramaRoomAccuracy, seconds());
      progress(line);
    }
  }

  // Outputs: model, sidecar, learning curve.
  if (modelOut.has_parent_path()) fs::create_directories(modelOut.parent_path());
  net->eval();
  detail::atomicTorchSave(net, modelOut);
  Json roomCodes = Json::array(), objectNames = Json::array();
  for (const std::string& c : roomTypeCodes()) roomCodes.push_back(c);
  for (const std::string& c : mpcat40Names()) objectNames.push_back(c);
  const Json sidecar = {{"model", "winnav ViewCnn"},
                        {"options", optionsJson(net->options())},
                        {"config", io::configToJson(config)},
                        {"roomClasses", roomCodes},
                        {"objectClasses", objectNames},
                        {"trainViews", numUsable},
                        {"valUnseen",
                         {{"viewRoomAccuracy", report.viewRoomAccuracy},
                          {"panoramaRoomAccuracy", report.panoramaRoomAccuracy},
                          {"objectMap", report.objectMap},
                          {"views", report.views},
                          {"panoramas", report.panoramas}}},
                        {"trainSeconds", seconds()}};
  writeFileAtomically(modelOut.string() + ".json", sidecar.dump(2) + '\n');
  {
    std::ostringstream out;
    out << "epoch,train_loss,val_unseen_view_accuracy\n";
    for (size_t i = 0; i < curveLoss.size(); ++i) {
      out << (i + 1) << ',' << curveLoss[i] << ',' << curveAccuracy[i] << '\n';
    }
    writeFileAtomically(modelOut.string() + ".curve.csv", out.str());
  }
  writeCurvePng(curveLoss, curveAccuracy, modelOut.string() + ".curve.png");
  return report;
}

CnnEvalReport evaluateViewCnn(const fs::path& root, const fs::path& modelPath,
                              const std::string& split, int32_t threads) {
  WINNAV_CHECK(threads >= 1, "evaluateViewCnn: threads must be >= 1, got ", threads);
  setTorchThreads(threads);
  LoadedModel model = loadModel(modelPath);
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const io::RoomLabels labels = io::loadRoomLabels(paths.roomLabels());
  const std::vector<HouseViews> houses = loadSplit(paths, labels, split, 0);
  const ViewSet set = renderViews(houses, horizonViews(12), model.imageWidth, model.imageHeight,
                                  true, threads, {}, split);
  return evaluateSet(model.net, set, 256);
}

std::unique_ptr<features::InMemoryStore> buildCnnFeatures(const fs::path& root,
                                                          const fs::path& modelPath,
                                                          const ProgressFn& progress,
                                                          int32_t threads) {
  WINNAV_CHECK(threads >= 1, "buildCnnFeatures: threads must be >= 1, got ", threads);
  setTorchThreads(threads);
  LoadedModel model = loadModel(modelPath);
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const int64_t dim = model.net->options().featureDim();
  auto store = std::make_unique<features::InMemoryStore>(static_cast<int32_t>(dim),
                                                         "cnn:" + modelPath.string());
  std::vector<int32_t> all(36);
  std::iota(all.begin(), all.end(), 0);
  const std::vector<std::string> scans = io::loadScanList(paths.scanList());
  torch::NoGradGuard noGrad;
  for (size_t si = 0; si < scans.size(); ++si) {
    const HouseViews house = loadHouseViews(paths, nullptr, scans[si]);
    const ViewSet set = renderViews({house}, all, model.imageWidth, model.imageHeight, false,
                                    threads, {}, scans[si]);
    std::vector<torch::Tensor> parts;
    for (int64_t b = 0; b < set.size; b += 252) {
      const torch::Tensor index = torch::arange(b, std::min(set.size, b + 252), torch::kInt64);
      parts.push_back(model.net->encode(batchInput(set, index)));
    }
    const torch::Tensor feats = (parts.empty() ? torch::zeros({0, dim}) : torch::cat(parts)).contiguous();
    const float* f = feats.data_ptr<float>();
    for (size_t i = 0; i < house.viewpoints.size(); ++i) {
      const size_t offset = i * 36;
      std::vector<float> values(f + offset * dim, f + (offset + 36) * dim);
      std::vector<float> depth(set.centreDepthM.begin() + offset, set.centreDepthM.begin() + offset + 36);
      store->put(features::featureKey(scans[si], house.viewpoints[i].id), values, depth);
    }
    if (progress) {
      progress("cnn features: scan " + std::to_string(si + 1) + "/" + std::to_string(scans.size()) +
               " " + bar(static_cast<double>(si + 1) / static_cast<double>(scans.size())));
    }
  }
  return store;
}

double benchCnnViewsPerSecond(const fs::path& root, const fs::path& modelPath, int32_t batch,
                              int32_t threads) {
  WINNAV_CHECK(batch >= 1 && batch <= 4096, "benchCnnViewsPerSecond: batch must be in 1..4096, got ",
               batch);
  WINNAV_CHECK(threads >= 1, "benchCnnViewsPerSecond: threads must be >= 1, got ", threads);
  setTorchThreads(threads);
  LoadedModel model = loadModel(modelPath);
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const std::vector<std::string> scans = io::loadScanList(paths.scanList());
  WINNAV_CHECK(!scans.empty(), paths.scanList().string(), ": no scans");
  HouseViews house = loadHouseViews(paths, nullptr, scans.front());
  // Enough panoramas for one batch (at least 2), rendered once.
  const size_t panoramas = std::min(house.viewpoints.size(), static_cast<size_t>(batch / 36 + 2));
  house.viewpoints.resize(panoramas);
  house.ownRoomClass.resize(panoramas);
  std::vector<int32_t> all(36);
  std::iota(all.begin(), all.end(), 0);
  const ViewSet set = renderViews({house}, all, model.imageWidth, model.imageHeight, false,
                                  threads, {}, scans.front());
  WINNAV_CHECK(set.size > 0, scans.front(), ": no viewpoints to benchmark on");
  const torch::Tensor index = torch::arange(batch, torch::kInt64).remainder(set.size);
  torch::NoGradGuard noGrad;
  model.net->encode(batchInput(set, index));  // warm-up
  int64_t views = 0;
  const Timer timer;
  double elapsed = 0;
  while (elapsed < 1.0 || views < 3 * batch) {
    model.net->encode(batchInput(set, index));
    views += batch;
    elapsed = timer.seconds();
  }
  return static_cast<double>(views) / elapsed;
}

namespace detail {

SavedModel loadSavedModel(const std::filesystem::path& modelPath) {
  LoadedModel m = loadModel(modelPath);
  return {m.net, m.imageWidth, m.imageHeight};
}

void packViewForModel(const world::ViewImage& view, int32_t w, int32_t h, uint8_t* dst) {
  packView(view, w, h, dst);
}

}  // namespace detail

}  // namespace winnav::train
