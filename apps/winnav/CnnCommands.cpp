// The CNN parts of `winnav features` (LibTorch lives behind winnav_train).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "Commands.h"
#include "ConfigFlags.h"
#include "winnav/core/Timer.h"
#include "winnav/train/CnnTrainer.h"

namespace winnav::cli {
namespace {

struct FeaturesTrainOptions {
  std::string data, out;
  train::CnnTrainConfig config;
};

struct FeaturesEvalOptions {
  std::string data, model, split = "val_unseen";
};

void featuresTrainCnn(const FeaturesTrainOptions& o) {
  const std::filesystem::path out(o.out);
  std::error_code ec;
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path(), ec);
  const Timer timer;
  const auto report = train::trainViewCnn(o.data, o.config, o.out, logLine);
  std::printf("trained in %.0f s; model %s, learning curve %s.curve.csv / .png\n", timer.seconds(),
              o.out.c_str(), o.out.c_str());
  std::printf("val_unseen: room-type accuracy %.1f %% per view (%lld views), %.1f %% per panorama "
              "(%lld panoramas); object-presence mAP %.1f %%\n",
              100 * report.viewRoomAccuracy, static_cast<long long>(report.views),
              100 * report.panoramaRoomAccuracy, static_cast<long long>(report.panoramas),
              100 * report.objectMap);
}

void featuresEvalCnn(const FeaturesEvalOptions& o) {
  const Timer timer;
  const auto report = train::evaluateViewCnn(o.data, o.model, o.split);
  std::printf("%s (%.0f s): room-type accuracy %.1f %% per view (%lld views, most frequent class %.1f %%), "
              "%.1f %% per panorama (%lld panoramas); object-presence mAP %.1f %%\n",
              o.split.c_str(), timer.seconds(), 100 * report.viewRoomAccuracy, static_cast<long long>(report.views),
              100 * report.viewRoomMajorityRate, 100 * report.panoramaRoomAccuracy,
              static_cast<long long>(report.panoramas), 100 * report.objectMap);
}

}  // namespace

std::unique_ptr<features::InMemoryStore> buildCnnStore(const std::string& data, const std::string& model) {
  return train::buildCnnFeatures(data, model, logLine);
}

void benchCnnExtraction(const std::string& data, const std::string& model, int32_t batchSize) {
  const double vps = train::benchCnnViewsPerSecond(data, model, batchSize);
  std::printf("CNN feature extraction: %.0f views/s (batch %d, 2 threads, rendering excluded)\n", vps,
              batchSize);
}

void registerCnnCommands(CLI::App& features) {
  auto ft = std::make_shared<FeaturesTrainOptions>();
  auto* ftCmd = features.add_subcommand("train-cnn", "Train the CNN view encoder on a procedural world's train houses");
  ftCmd->add_option("--data", ft->data, "procedural dataset root")->required();
  ftCmd->add_option("--out", ft->out, "model file (MODEL.pt)")->required();
  addConfigFlags(ftCmd, ft->config);
  ftCmd->callback([ft] { featuresTrainCnn(*ft); });
  auto fe = std::make_shared<FeaturesEvalOptions>();
  auto* feCmd = features.add_subcommand("eval-cnn", "Room-type accuracy (views, panoramas) and object mAP of a CNN");
  feCmd->add_option("--data", fe->data, "procedural dataset root")->required();
  feCmd->add_option("--model", fe->model, "model file (MODEL.pt)")->required();
  feCmd->add_option("--split", fe->split, "split whose houses are evaluated");
  feCmd->callback([fe] { featuresEvalCnn(*fe); });
}

}  // namespace winnav::cli
