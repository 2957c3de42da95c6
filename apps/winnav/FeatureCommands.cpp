// `winnav features ...` and `winnav bench features`.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <set>

#include "Commands.h"
#include "ConfigFlags.h"
#include "winnav/bench/FeatureStoreBench.h"
#include "winnav/core/Error.h"
#include "winnav/core/Timer.h"
#include "winnav/core/ViewGrid.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/features/SemanticSensor.h"
#include "winnav/io/DatasetPaths.h"

namespace winnav::cli {
namespace {

struct FeaturesInfoOptions {
  std::string file;
};

struct FeaturesConvertOptions {
  std::string in, out;
};

struct BenchFeaturesOptions {
  std::string file, data, model;
  int32_t batchSize = 64;
};

}  // namespace

void featuresBuild(const FeaturesBuildOptions& o) {
  features::checkStoreExtension(o.out);  // before a build that may take minutes
  io::DatasetPaths::open(o.data).refuseInputAsOutput(o.out, "--out");
  const Timer timer;
  std::unique_ptr<features::InMemoryStore> store;
  if (o.kind == "semantic") {
    store = features::buildSemanticFeatures(o.data, o.semantic, [](int32_t done, int32_t total) {
      countProgress("semantic features: scans", done, total);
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
  const double buildS = timer.seconds();
  std::error_code ec;
  if (o.out.has_parent_path()) std::filesystem::create_directories(o.out.parent_path(), ec);
  features::writeStore(*store, o.out);
  std::cout << o.kind << " features of " << store->size() << " viewpoints, [36, " << store->dim()
            << "] each, built in " << buildS << " s, written to " << o.out.string() << '\n';
}

namespace {

void featuresInfo(const FeaturesInfoOptions& o) {
  const Timer timer;
  const auto store = features::loadStore(o.file);
  const double loadS = timer.seconds();
  const auto keys = store->keys();
  std::set<std::string> scans;
  size_t withDepth = 0;
  double sum = 0, sumSq = 0, lo = INFINITY, hi = -INFINITY;
  const size_t per = static_cast<size_t>(kNumViews) * store->dim();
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
    if (const size_t dropped = features::keysWithDepth(*store)) {
      std::cerr << "note: the TSV layout has no depth summaries; those of " << dropped << " keys were not written\n";
    }
  }
  std::cout << "converted " << store->size() << " keys [36, " << store->dim() << "] from " << o.in
            << " to " << o.out << '\n';
}

void benchFeatures(const BenchFeaturesOptions& o) {
  const bench::FeatureStoreBenchResult r = bench::runFeatureStoreBench(o.file);
  std::printf("feature store %s: %zu keys, lookup latency %.0f ns (random keys, 200k lookups; checksum %.3g)\n",
              o.file.c_str(), r.keys, r.lookupNs, r.checksum);
  if (!o.model.empty()) benchCnnExtraction(o.data, o.model, o.batchSize);
}

}  // namespace

void registerFeatureCommands(CLI::App& app) {
  auto* feat = app.add_subcommand("features", "View features: build, train the CNN, inspect, convert");
  feat->require_subcommand(1);
  auto fb = std::make_shared<FeaturesBuildOptions>();
  auto* fbCmd = feat->add_subcommand("build", "Build view features for every viewpoint of a dataset root");
  fbCmd->add_option("--data", fb->data, "dataset root")->required();
  fbCmd->add_option("--kind", fb->kind, "semantic | cnn")->check(CLI::IsMember({"semantic", "cnn"}));
  fbCmd->add_option("--model", fb->model, "CNN model for --kind cnn (default ROOT/models/cnn.pt, from features train-cnn)");
  addConfigFlags(fbCmd, fb->semantic);
  fbCmd->add_option("--out", fb->out, "output .hdf5 (or .tsv)")->required();
  fbCmd->callback([fb] { featuresBuild(*fb); });
  registerCnnCommands(*feat);
  auto fi = std::make_shared<FeaturesInfoOptions>();
  auto* fiCmd = feat->add_subcommand("info", "Keys, shape, dtype and value statistics of a feature file");
  fiCmd->add_option("file", fi->file, "feature file (.hdf5/.h5/.tsv)")->required();
  fiCmd->callback([fi] { featuresInfo(*fi); });
  auto fc = std::make_shared<FeaturesConvertOptions>();
  auto* fcCmd = feat->add_subcommand("convert", "Convert between HDF5 and TSV feature files");
  fcCmd->add_option("in", fc->in, "input file")->required();
  fcCmd->add_option("out", fc->out, "output file")->required();
  fcCmd->callback([fc] { featuresConvert(*fc); });
}

void registerFeatureBench(CLI::App& bench) {
  auto o = std::make_shared<BenchFeaturesOptions>();
  auto* cmd = bench.add_subcommand("features", "Feature store lookup latency and CNN extraction views/s");
  cmd->add_option("--features", o->file, "feature file")->required();
  cmd->add_option("--data", o->data, "procedural dataset root (for --model)");
  cmd->add_option("--model", o->model, "CNN model: also measure extraction views/s");
  cmd->add_option("--batch", o->batchSize, "batch size")->check(CLI::Range(1, 4096));
  cmd->callback([o] { benchFeatures(*o); });
}

}  // namespace winnav::cli
