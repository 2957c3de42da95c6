// `winnav features ...` and `winnav bench features`.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <set>

#include "Commands.h"
#include "winnav/core/Error.h"
#include "winnav/core/Rng.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/features/SemanticSensor.h"

namespace winnav::cli {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void progressLine(const std::string& what, int32_t done, int32_t total) {
  if (isatty(fileno(stderr))) {
    std::fprintf(stderr, "\r%s %d/%d", what.c_str(), done, total);
    if (done == total) std::fprintf(stderr, "\n");
  } else if (done == total || (4 * done / total) != (4 * (done - 1) / total)) {
    std::fprintf(stderr, "%s %d/%d\n", what.c_str(), done, total);
  }
}

}  // namespace

void featuresBuild(const FeaturesBuildOptions& o) {
  features::checkStoreExtension(o.out);  // before a build that may take minutes
  const auto t0 = Clock::now();
  std::unique_ptr<features::InMemoryStore> store;
  if (o.kind == "semantic") {
    features::SemanticConfig config;
    config.noise = o.noise;
    config.seed = o.seed;
    store = features::buildSemanticFeatures(o.data, config, [](int32_t done, int32_t total) {
      progressLine("semantic features: scans", done, total);
    });
  } else {
    // The model defaults to where `features train-cnn` is told to put it in the README.
    const std::filesystem::path model =
        o.model.empty() ? std::filesystem::path(o.data) / "models" / "cnn.pt" : std::filesystem::path(o.model);
    std::error_code ec;
    WINNAV_CHECK(std::filesystem::is_regular_file(model, ec), "--model: ", model.string(),
                 " does not exist; train one with: winnav features train-cnn --data ", o.data,
                 " --out ", model.string());
    store = buildCnnStore(o.data, model.string());
  }
  const double buildS = secondsSince(t0);
  std::error_code ec;
  if (o.out.has_parent_path()) std::filesystem::create_directories(o.out.parent_path(), ec);
  features::writeStore(*store, o.out);
  std::cout << o.kind << " features of " << store->size() << " viewpoints, [36, " << store->dim()
            << "] each, built in " << buildS << " s, written to " << o.out.string() << '\n';
}

void featuresInfo(const FeaturesInfoOptions& o) {
  const auto t0 = Clock::now();
  const auto store = features::loadStore(o.file);
  const double loadS = secondsSince(t0);
  const auto keys = store->keys();
  std::set<std::string> scans;
  size_t withDepth = 0;
  double sum = 0, sumSq = 0, lo = INFINITY, hi = -INFINITY;
  const size_t per = static_cast<size_t>(features::kNumViews) * store->dim();
  for (const auto& key : keys) {
    scans.insert(key.substr(0, key.rfind('_')));
    withDepth += store->depthM(key) != nullptr;
    const float* f = store->features(key);
    for (size_t i = 0; i < per; ++i) {
      sum += f[i];
      sumSq += static_cast<double>(f[i]) * f[i];
      lo = std::min(lo, static_cast<double>(f[i]));
      hi = std::max(hi, static_cast<double>(f[i]));
    }
  }
  const double n = static_cast<double>(per * keys.size());
  const double mean = sum / n;
  std::printf("file      %s (loaded in %.2f s)\n", o.file.c_str(), loadS);
  std::printf("keys      %zu viewpoints in %zu scans (e.g. %s)\n", keys.size(), scans.size(),
              keys.empty() ? "-" : keys.front().c_str());
  std::printf("shape     [36, %d] per key, float32 in memory (float64 files are converted)\n", store->dim());
  std::printf("values    min %.4g  max %.4g  mean %.4g  std %.4g\n", lo, hi, mean,
              std::sqrt(std::max(0.0, sumSq / n - mean * mean)));
  std::printf("depth     %zu of %zu keys have a per-view depth summary\n", withDepth, keys.size());
}

void featuresConvert(const FeaturesConvertOptions& o) {
  features::checkStoreExtension(o.out);
  const auto store = features::loadStore(o.in);
  features::writeStore(*store, o.out);
  if (std::filesystem::path(o.out).extension() == ".tsv") {
    if (const size_t dropped = features::tsvDropsDepth(*store)) {
      std::cerr << "note: the TSV layout has no depth summaries; those of " << dropped << " keys were not written\n";
    }
  }
  std::cout << "converted " << store->size() << " keys [36, " << store->dim() << "] from " << o.in
            << " to " << o.out << '\n';
}

void benchFeatures(const BenchFeaturesOptions& o) {
  const auto store = features::loadStore(o.file);
  const auto keys = store->keys();
  WINNAV_CHECK(!keys.empty(), o.file, ": no keys");
  Rng rng(1);
  std::vector<size_t> order(200000);
  for (auto& i : order) i = static_cast<size_t>(rng.uniformInt(0, static_cast<int64_t>(keys.size()) - 1));
  double sink = 0;
  const auto t0 = Clock::now();
  for (const size_t i : order) sink += store->features(keys[i])[0];
  const double ns = 1e9 * secondsSince(t0) / static_cast<double>(order.size());
  std::printf("feature store %s: %zu keys, lookup latency %.0f ns (random keys, 200k lookups; checksum %.3g)\n",
              o.file.c_str(), keys.size(), ns, sink);
  if (!o.model.empty()) benchCnnExtraction(o.data, o.model, o.batchSize);
}

}  // namespace winnav::cli
