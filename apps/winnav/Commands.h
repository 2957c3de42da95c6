#pragma once
// Command implementations of the winnav CLI: each takes parsed options, calls the library and
// prints. Errors propagate as winnav::Error and are reported by main().
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace winnav::features {
class InMemoryStore;
}

namespace winnav::cli {

/// A left-aligned first column, right-aligned others, and a rule under the header.
void printTable(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);
/// `value` with `digits` decimals.
std::string fixed(double value, int digits = 2);

struct InspectOptions {
  std::string data, scan, viewpoint;
  double headingRad = 0, elevationRad = 0;
};
void simInspect(const InspectOptions& o);

struct AgentRunOptions {
  std::string agent = "shortest", data, task = "r2r", split = "val_unseen", out;
  std::string run, map;  ///< a trained agent's run folder (then --agent is ignored); map override
  uint64_t seed = 0;
};
void agentRun(const AgentRunOptions& o);

struct EvalOptions {
  std::string data, task = "r2r", split = "val_unseen", preds, perEpisode;
  bool json = false;
};
void evaluate(const EvalOptions& o);

struct BaselinesOptions {
  std::string data, split = "val_unseen";
  uint64_t seed = 0;
  bool json = false;
};
/// The main job until the procedural world exists: every rule-based agent on R2R and REVERIE.
void baselines(const BaselinesOptions& o);

struct BenchOptions {
  std::string data, split = "val_unseen";
  int32_t batchSize = 64, repeats = 3;
};
void benchEnv(const BenchOptions& o);
void benchEval(const BenchOptions& o);

struct WorldGenerateOptions {
  std::string out;
  int32_t houses = 0;  ///< 0: the default benchmark (60 / 10 / 10)
  uint64_t seed = 0;
  bool render = false;
};
void worldGenerate(const WorldGenerateOptions& o);

struct WorldRenderOptions {
  std::string data, scan, viewpoint, out;
  int32_t view = -1;  ///< -1: the whole panorama (3 rows of 12 views)
  int32_t widthPx = 160, heightPx = 120;
};
void worldRender(const WorldRenderOptions& o);

struct WorldPlanOptions {
  std::string data, scan, out;
  int64_t pathId = -1;
};
void worldPlan(const WorldPlanOptions& o);

struct WorldCalibrateOptions {
  std::string data, out;
};
void worldCalibrate(const WorldCalibrateOptions& o);

struct WorldStatsOptions {
  std::string data, compare;
};
void worldStats(const WorldStatsOptions& o);

struct BenchWorldOptions {
  int32_t houses = 10;
  uint64_t seed = 0;
};
void benchWorld(const BenchWorldOptions& o);

struct FeaturesBuildOptions {
  std::string data, kind = "semantic", model;
  std::filesystem::path out;
  double noise = 0;
  uint64_t seed = 0;
};
void featuresBuild(const FeaturesBuildOptions& o);
struct FeaturesInfoOptions {
  std::string file;
};
void featuresInfo(const FeaturesInfoOptions& o);
struct FeaturesConvertOptions {
  std::string in, out;
};
void featuresConvert(const FeaturesConvertOptions& o);
struct FeaturesTrainOptions {
  std::string data, out;
  int32_t epochs = 0;  ///< 0: the trainer's default
  uint64_t seed = 0;
};
void featuresTrainCnn(const FeaturesTrainOptions& o);
struct FeaturesEvalOptions {
  std::string data, model, split = "val_unseen";
};
void featuresEvalCnn(const FeaturesEvalOptions& o);
struct BenchFeaturesOptions {
  std::string file, data, model;
  int32_t batchSize = 64;
};
void benchFeatures(const BenchFeaturesOptions& o);
/// CNN features of every viewpoint of a procedural root (CnnCommands.cpp).
std::unique_ptr<features::InMemoryStore> buildCnnStore(const std::string& data, const std::string& model);
void benchCnnExtraction(const std::string& data, const std::string& model, int32_t batchSize);

struct KnowledgeBuildOptions {
  std::string data, from = "labels", model, out, check = "depth";
  bool sweep = false;
  int32_t grid = 5;
  double cellM = 0.5;
};
void knowledgeBuild(const KnowledgeBuildOptions& o);
struct KnowledgeAdjacencyOptions {
  std::string data, out, compare;
};
void knowledgeAdjacency(const KnowledgeAdjacencyOptions& o);
struct KnowledgeMapOptions {
  std::string data, scan, viewpoint, out;
  double headingRad = 0;
  int32_t grid = 5;
  double cellM = 0.5;
};
void knowledgeMap(const KnowledgeMapOptions& o);
struct KnowledgeScoreOptions {
  std::string data, model, split = "val_unseen", check = "depth";
};
void knowledgeScore(const KnowledgeScoreOptions& o);

struct LocalityTrainOptions {
  std::string data, features, out, grids;
  int32_t grid = 5, epochs = 0, maxTrainPaths = 0;
  int64_t hidden = 0;  ///< LSTM state size; 0 = the trainer's default
  double cellM = 0.5;
  uint64_t seed = 0;
  bool resume = false;
};
void localityTrain(const LocalityTrainOptions& o);
struct LocalityEvalOptions {
  std::string data, run, split = "val_unseen", features;
  bool json = false;
};
void localityEval(const LocalityEvalOptions& o);
struct LocalityShowOptions {
  std::string data, run, scan, viewpoint, out, features;
  double headingRad = 0;
};
void localityShow(const LocalityShowOptions& o);
struct BenchLocalityOptions {
  int32_t grid = 5, threads = 2;
  int64_t dim = 128;
};
void benchLocality(const BenchLocalityOptions& o);

struct TokenizeOptions {
  std::string vocab, text;
  int32_t maxLength = 80;
};
/// `winnav tokenize`: {"tokens": [...], "ids": [...]} per instruction (--text - : one per stdin line).
void tokenize(const TokenizeOptions& o);

struct TrainOptions {
  std::string data, features, agent = "tdstp", map = "predicted", profile = "small", device = "cpu", out,
      locality, vocab, textWeights;
  int32_t iterations = 0, validateEvery = 0, batchSize = 0, maxTrainEpisodes = 0, maxEvalEpisodes = 0, warmup = -1;
  double ilWeight = -1, rlWeight = -1, historyTeacherWeight = -1, lr = 0, featureDropout = -1;  ///< < 0 / 0: the trainer's default
  uint64_t seed = 0;
  bool resume = false;
};
/// `winnav train`: IL + A2C training of a navigation agent into a run folder.
void trainAgent(const TrainOptions& o);

struct DemoOptions {
  std::string data;              ///< empty: a freshly generated default procedural world
  std::string out = "build/demo";
  int32_t iterations = 0;        ///< per agent; 0: the demo's default
  int32_t seeds = 1;
  int32_t jobs = 0;              ///< training runs at a time; 0: the number of cores (at most 5)
  int32_t grid = 0;              ///< locality map cells per side; 0: 5 on the procedural world, 9 with --data
  uint64_t seed = 0;
};
/// The main job: world, features, knowledge, predictor, the four agents, one results table.
void demo(const DemoOptions& o);

struct BenchAgentOptions {
  std::string profile = "small";
  int64_t dim = 74;
  int32_t threads = 2;
};
void benchAgent(const BenchAgentOptions& o);

/// --data if given, else the shared Matterport3D data (../shared/data/mp3d); throws if neither.
std::string resolveDataRoot(const std::string& given);

}  // namespace winnav::cli
