// The CNN parts of `winnav features` (LibTorch lives behind winnav_train).
#include <chrono>
#include <cstdio>

#include "Commands.h"
#include "winnav/train/CnnTrainer.h"

namespace winnav::cli {
namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

std::unique_ptr<features::InMemoryStore> buildCnnStore(const std::string& data, const std::string& model) {
  return train::buildCnnFeatures(data, model, [](const std::string& line) {
    std::fprintf(stderr, "%s\n", line.c_str());
  });
}

void benchCnnExtraction(const std::string& data, const std::string& model, int32_t batchSize) {
  const double vps = train::benchCnnViewsPerSecond(data, model, batchSize);
  std::printf("CNN feature extraction: %.0f views/s (batch %d, 2 threads, rendering excluded)\n", vps,
              batchSize);
}

void featuresTrainCnn(const FeaturesTrainOptions& o) {
  train::CnnTrainConfig config;
  if (o.epochs > 0) config.epochs = o.epochs;
  config.seed = o.seed;
  const std::filesystem::path out(o.out);
  std::error_code ec;
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path(), ec);
  const auto t0 = Clock::now();
  const auto report = train::trainViewCnn(o.data, config, o.out, [](const std::string& line) {
    std::fprintf(stderr, "%s\n", line.c_str());
  });
  std::printf("trained in %.0f s; model %s, learning curve %s.curve.csv / .png\n", secondsSince(t0),
              o.out.c_str(), o.out.c_str());
  std::printf("val_unseen: room-type accuracy %.1f %% per view (%lld views), %.1f %% per panorama "
              "(%lld panoramas); object-presence mAP %.1f %%\n",
              100 * report.viewRoomAccuracy, static_cast<long long>(report.views),
              100 * report.panoramaRoomAccuracy, static_cast<long long>(report.panoramas),
              100 * report.objectMap);
}

void featuresEvalCnn(const FeaturesEvalOptions& o) {
  const auto t0 = Clock::now();
  const auto report = train::evaluateViewCnn(o.data, o.model, o.split);
  std::printf("%s (%.0f s): room-type accuracy %.1f %% per view (%lld views, most frequent class %.1f %%), "
              "%.1f %% per panorama (%lld panoramas); object-presence mAP %.1f %%\n",
              o.split.c_str(), secondsSince(t0), 100 * report.viewRoomAccuracy, static_cast<long long>(report.views),
              100 * report.viewRoomMajorityRate, 100 * report.panoramaRoomAccuracy,
              static_cast<long long>(report.panoramas), 100 * report.objectMap);
}

}  // namespace winnav::cli
