#include "AgentContext.h"

#include <tuple>

#include "RunFolder.h"
#include "winnav/core/Error.h"
#include "winnav/io/JsonReader.h"

namespace winnav::train::detail {
namespace fs = std::filesystem;

models::NavAgentOptions agentOptions(const AgentContext& c) {
  const models::AgentKind kind = c.config.agent;
  models::NavAgentOptions o = c.config.profile == Profile::kPaper
                                  ? models::NavAgentOptions::paper(kind, c.store->dim())
                                  : models::NavAgentOptions::small(kind, c.store->dim());
  o.text.vocabSize = static_cast<int64_t>(c.tokenizer->size());
  o.dropout = c.config.dropout;
  o.text.dropout = c.config.dropout;
  o.featureDropout = c.config.featureDropout;
  o.maxSteps = std::max<int64_t>(o.maxSteps, c.config.maxActions + 1);
  return o;
}

AgentSplit loadAgentSplit(const AgentContext& c, const std::string& split, int32_t maxEpisodes) {
  AgentSplit d{eval::TaskData::load(c.root, io::Task::kR2R, split), {}, {}};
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

AgentContext loadAgentContext(const fs::path& root, const AgentTrainConfig& config, const AgentProgressFn& progress) {
  config.validate();
  AgentContext c;
  c.config = config;
  c.root = root;
  if (config.device == Device::kCuda) {
    WINNAV_CHECK(torch::cuda::is_available(), "agent: --device cuda, but LibTorch sees no CUDA device");
    c.device = torch::Device(torch::kCUDA);
  }
  WINNAV_CHECK(fs::exists(config.features), config.features.string(),
               ": no such features file (build one with: winnav features build --data ", root.string(), ")");
  c.store = features::loadStore(config.features);
  const fs::path vocab = config.vocab.empty() ? text::defaultVocabulary() : config.vocab;
  WINNAV_CHECK(!vocab.empty(), "agent: no vocabulary (../shared/data/bert-base-uncased/vocab.txt is absent; give --vocab)");
  c.tokenizer = text::WordPieceTokenizer::load(vocab);
  if (models::usesLocality(config.agent)) {
    WINNAV_CHECK(!config.locality.empty(), "agent ", models::agentKindName(config.agent),
                 ": needs a Locality Predictor run (--locality RUN, from: winnav locality train)");
    c.predictor = loadFrozenPredictor(config.locality);
    WINNAV_CHECK(c.predictor->featureDim == c.store->dim(), (config.locality / "config.json").string(),
                 ": the predictor was trained on features of D=", c.predictor->featureDim, ", ",
                 config.features.string(), " has D=", c.store->dim());
    c.predictor->net->to(c.device);
    c.mapConfig.grid = c.predictor->grid;
    c.mapConfig.cellM = c.predictor->cellM;
    if (config.map == MapSource::kGroundTruth || config.map == MapSource::kRandomDirection) {
      if (progress) progress(std::string("locality map ground truth for the map source '") + enumName(config.map) + "'...");
      c.table = knowledge::LocalityMapTable::build(root, c.mapConfig);
    }
  }
  return c;
}

models::NavAgent loadAgentModel(const AgentContext& c, const fs::path& file) {
  torch::manual_seed(c.config.seed);
  models::NavAgent net(agentOptions(c));
  RunFolder(file.parent_path()).loadModel(net, file.filename().string(), "agent", "the run has not validated yet");
  net->to(c.device);
  return net;
}

AgentRunConfig readAgentRunConfig(const fs::path& runDir) {
  const RunFolder run(runDir);
  AgentRunConfig r;
  std::tie(r.config, r.json) = run.readTrainConfig<AgentTrainConfig>("train an agent with: winnav train");
  const io::JsonWhere where(run.file("config.json").string());
  r.data = io::asString(io::requireField(r.json, "data", where), where.field("data"));
  return r;
}

}  // namespace winnav::train::detail
