#include "LocalityRun.h"

#include <tuple>

#include "LocalityData.h"
#include "MapClasses.h"
#include "RunFolder.h"
#include "winnav/train/LocalityTrainer.h"

namespace winnav::train {
namespace fs = std::filesystem;

models::LocalityPredictorOptions localityPredictorOptions(const LocalityTrainConfig& c, int64_t dim) {
  models::LocalityPredictorOptions o;
  o.grid = c.grid;
  o.cellM = c.cellM;
  o.featureDim = dim;
  o.mapChannels = c.mapChannels;
  o.decoderDim = c.decoderDim;
  o.hiddenDim = c.hiddenDim;
  o.actionDim = c.actionDim;
  o.numClasses = detail::kMapClasses;
  o.dropout = c.dropout;
  return o;
}

namespace detail {

LocalityRunConfig readLocalityRun(const fs::path& runDir) {
  const RunFolder run(runDir);
  LocalityRunConfig r;
  io::Json j;
  std::tie(r.config, j) = run.readTrainConfig<LocalityTrainConfig>("train a predictor with: winnav locality train");
  const io::JsonWhere where(run.file("config.json").string());
  r.features = io::asString(io::requireField(j, "features", where), where.field("features"));
  r.dim = io::asInt(io::requireField(j, "feature_dim", where), where.field("feature_dim"));
  return r;
}

models::LocalityPredictor loadBestPredictor(const fs::path& runDir, const LocalityRunConfig& run) {
  models::LocalityPredictor net(localityPredictorOptions(run.config, run.dim));
  RunFolder(runDir).loadModel(net, "best.pt", "model", "the run has not finished an epoch");
  net->eval();
  return net;
}

FrozenPredictor loadFrozenPredictor(const fs::path& runDir) {
  const LocalityRunConfig run = readLocalityRun(runDir);
  FrozenPredictor p;
  p.net = loadBestPredictor(runDir, run);
  for (auto& param : p.net->parameters()) param.set_requires_grad(false);
  p.maps = mapConfigOf(run.config);
  p.featureDim = run.dim;
  p.features = run.features;
  return p;
}

}  // namespace detail
}  // namespace winnav::train
