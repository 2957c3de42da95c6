#include "AgentContext.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <tuple>

#include "RunFolder.h"
#include "winnav/core/Error.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/core/Rng.h"
#include "winnav/features/ObjectCategories.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/JsonReader.h"
#include "winnav/train/AgentProfile.h"

namespace winnav::train::detail {
namespace fs = std::filesystem;

models::NavAgentOptions agentOptions(const AgentContext& c) {
  const models::AgentKind kind = c.config.agent;
  models::NavAgentOptions o = profileOptions(c.config.profile, kind, c.store->dim());
  o.text.vocabSize = static_cast<int64_t>(c.tokenizer->size());
  o.dropout = c.config.dropout;
  o.text.dropout = c.config.dropout;
  o.featureDropout = c.config.featureDropout;
  o.roomPriorEps = c.config.roomPriorEps;
  o.maxSteps = std::max<int64_t>(o.maxSteps, c.config.maxActions + 1);
  o.objects = c.config.task == io::Task::kReverie;
  return o;
}

namespace {

// Token ids and instructed room types of episodes [from, size).
void tokenize(const AgentContext& c, AgentSplit& d, size_t from) {
  for (size_t i = from; i < d.task.episodes.size(); ++i) {
    const sim::Episode& ep = d.task.episodes[i];
    const std::string& instr = d.task.episodes.records()[ep.record].instructions[ep.instruction];
    const auto enc = c.tokenizer->encode(instr, c.config.maxInstrTokens);
    d.ids.emplace_back(enc.ids.begin(), enc.ids.end());
    d.roomType.push_back(knowledge::instructedRoomType(instr));
  }
}

// Element k of the per-epoch seeded permutations of [0, n): epoch k / n, position k % n.
size_t permuted(uint64_t seed, size_t k, size_t n) {
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  Rng rng = Rng::forItem(seed, k / n);
  std::shuffle(order.begin(), order.end(), rng.engine());
  return order[k % n];
}

// Category and name pieces of every object the split's viewpoints see.
void objectWords(const AgentContext& c, AgentSplit& d) {
  const features::ObjectCategories categories(c.root);
  const graph::GraphSet& graphs = d.task.graphs;
  const io::DatasetPaths paths = io::DatasetPaths::open(c.root);
  d.objectWords.resize(static_cast<size_t>(graphs.numScans()));
  for (int32_t s = 0; s < graphs.numScans(); ++s) {
    const graph::NavGraph& g = graphs.graph(s);
    const features::ScanObjectCategories scan = categories.scan(g.scan());
    auto& words = d.objectWords[static_cast<size_t>(s)];
    for (graph::NodeId n = 0; n < g.numNodes(); ++n) {
      for (const sim::SeenObject& o : d.task.objects->seenObjects(s, n)) {
        if (words.count(o.objId) > 0) continue;
        ObjectWords w;
        const std::string file = (paths.bboxDir() / (g.scan() + "_" + g.viewpointId(n) + ".json")).string();
        w.category = scan.of(o.objId, o.name, file);
        std::string name = o.name;
        std::replace(name.begin(), name.end(), '#', ' ');
        const auto enc = c.tokenizer->encode(name, static_cast<int32_t>(kObjectNamePieces + 2));
        w.nameIds.assign(enc.ids.begin() + 1, enc.ids.end() - 1);  // without [CLS] and [SEP]
        std::string category = mpcat40Names()[static_cast<size_t>(std::clamp(w.category, 0, kNumObjectCategories - 1))];
        std::replace(category.begin(), category.end(), '_', ' ');
        const auto cat = c.tokenizer->encode(category, 16);
        w.categoryIds.assign(cat.ids.begin() + 1, cat.ids.end() - 1);
        words.emplace(o.objId, std::move(w));
      }
    }
  }
}

}  // namespace

// Without an augmented file A = 0 and every slot is the train split's, as before augmentation.
std::vector<size_t> iterationBatch(int32_t iteration, const AgentTrainConfig& config, const AgentSplit& train,
                                   const RankSpec& ranks) {
  const size_t perRank = static_cast<size_t>(config.batchSize);
  const size_t perIteration = perRank * static_cast<size_t>(ranks.worldSize);
  const size_t augmented = static_cast<size_t>(config.augmentedPerIteration(static_cast<int32_t>(perIteration)));
  const size_t numTrain = train.firstAugmented, numAugmented = train.numAugmented();
  const size_t before = static_cast<size_t>(iteration - 1);
  std::vector<size_t> out;
  for (size_t slot = static_cast<size_t>(ranks.rank) * perRank; out.size() < perRank; ++slot) {
    if (slot < augmented) {
      out.push_back(numTrain + permuted(config.seed * 7 + 5, before * augmented + slot, numAugmented));
    } else {
      out.push_back(permuted(config.seed * 7 + 3, before * (perIteration - augmented) + slot - augmented, numTrain));
    }
  }
  return out;
}

AgentSplit loadAgentSplit(const AgentContext& c, const std::string& split, int32_t maxEpisodes) {
  AgentSplit d;
  const io::Task task = c.config.task;
  d.task = eval::TaskData::load(c.root, task, split);
  if (maxEpisodes > 0 && d.task.episodes.size() > static_cast<size_t>(maxEpisodes)) {
    std::vector<io::EpisodeRecord> records;
    // Keep whole records (all instructions of a path) up to the limit.
    size_t count = 0;
    for (const io::EpisodeRecord& r : d.task.episodes.records()) {
      if (count >= static_cast<size_t>(maxEpisodes)) break;
      records.push_back(r);
      count += r.instructions.size();
    }
    d.task.episodes = sim::EpisodeSet::resolve(std::move(records), task, d.task.episodesFile.string(),
                                               d.task.graphs);
  }
  if (task == io::Task::kReverie) objectWords(c, d);
  WINNAV_CHECK(d.task.episodes.size() > 0, d.task.episodesFile.string(), ": no instructions");
  tokenize(c, d, 0);
  d.firstAugmented = d.task.episodes.size();
  return d;
}

AgentSplit loadTrainSplit(const AgentContext& c) {
  AgentSplit d = loadAgentSplit(c, "train", c.config.maxTrainEpisodes);
  if (c.config.aug.empty()) return d;
  const fs::path& file = c.config.aug;
  WINNAV_CHECK(fs::exists(file), file.string(), ": no such augmented file (write one with: winnav augment --data ",
               c.root.string(), " --out ", file.string(), ")");
  const io::Task task = c.config.task;
  std::vector<io::EpisodeRecord> augmented = io::loadEpisodes(task, file);
  WINNAV_CHECK(!augmented.empty(), file.string(), ": no augmented paths");
  for (size_t r = 0; r < augmented.size(); ++r) {
    const io::EpisodeRecord& record = augmented[r];
    const std::optional<int32_t> scan = d.task.graphs.find(record.scan);
    WINNAV_CHECK(scan.has_value(), file.string(), ": entry ", r, ": field 'scan': '", record.scan,
                 "' is not a scan of ", d.task.episodesFile.string(), " (augmented paths must lie in train houses)");
    if (task != io::Task::kReverie) continue;
    WINNAV_CHECK(record.objId.has_value(), file.string(), ": entry ", r,
                 ": no field 'objId' (an augmented REVERIE item needs its goal object)");
    WINNAV_CHECK(!d.task.objects->goalNodes(*scan, *record.objId).empty(), file.string(), ": entry ", r,
                 ": field 'objId': ", *record.objId, " is seen from no viewpoint of scan '", record.scan,
                 "' (REVERIE/BBox)");
  }
  // Paths and viewpoints checked against the graphs under the augmented file's own name.
  (void)sim::EpisodeSet::resolve(augmented, task, file.string(), d.task.graphs);
  std::vector<io::EpisodeRecord> records = d.task.episodes.records();
  records.insert(records.end(), augmented.begin(), augmented.end());
  const size_t first = d.task.episodes.size();
  d.task.episodes = sim::EpisodeSet::resolve(std::move(records), task,
                                             d.task.episodesFile.string() + " + " + file.string(), d.task.graphs);
  tokenize(c, d, first);
  d.firstAugmented = first;
  return d;
}

void replaceInstructions(const AgentContext& c, AgentSplit& d, InstructionSource source) {
  const sim::EpisodeSet& episodes = d.task.episodes;
  if (source == InstructionSource::kAsGiven || episodes.size() == 0) return;
  if (source == InstructionSource::kNone) {
    const int32_t none = knowledge::instructedRoomType("");
    for (size_t i = 0; i < d.ids.size(); ++i) {
      d.ids[i] = {c.tokenizer->clsId(), c.tokenizer->sepId()};
      d.roomType[i] = none;
    }
    return;
  }
  // Paths (records) in split order, per scan; each record's episodes by instruction number.
  std::map<int32_t, std::vector<int32_t>> recordsOfScan;
  std::map<int32_t, std::vector<size_t>> episodesOfRecord;
  for (size_t i = 0; i < episodes.size(); ++i) {
    const sim::Episode& ep = episodes[i];
    auto& mine = episodesOfRecord[ep.record];
    if (mine.empty()) recordsOfScan[ep.scanIndex].push_back(ep.record);
    mine.push_back(i);
  }
  WINNAV_CHECK(episodesOfRecord.size() > 1, d.task.episodesFile.string(),
               ": --instructions mismatched needs at least two paths, the split has one");
  const std::vector<std::vector<int64_t>> ids = d.ids;
  const std::vector<int32_t> rooms = d.roomType;
  for (auto scan = recordsOfScan.begin(); scan != recordsOfScan.end(); ++scan) {
    const std::vector<int32_t>& records = scan->second;
    auto nextScan = std::next(scan) == recordsOfScan.end() ? recordsOfScan.begin() : std::next(scan);
    for (size_t r = 0; r < records.size(); ++r) {
      const int32_t other = records.size() > 1 ? records[(r + 1) % records.size()] : nextScan->second.front();
      const std::vector<size_t>& from = episodesOfRecord[other];
      const std::vector<size_t>& to = episodesOfRecord[records[r]];
      for (size_t k = 0; k < to.size(); ++k) {
        const size_t j = from[std::min(k, from.size() - 1)];
        d.ids[to[k]] = ids[j];
        d.roomType[to[k]] = rooms[j];
      }
    }
  }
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
    if (config.map == MapSource::kPredicted) features::requireDepth(features::keysWithDepth(*c.store), config.features.string());
    c.predictor->net->to(c.device);
    c.mapConfig = c.predictor->maps;  // GT maps by the predictor's grid and rule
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

void loadInitialModel(models::NavAgent& net, const fs::path& file) {
  // A REVERIE agent may start from an R2R one: its object parts then keep their fresh weights.
  loadInitialWeights(*net, file, "agent", "a run of the same agent kind and profile, features and vocabulary",
                     [](const std::string& name) {
                       return name.rfind("obj_", 0) == 0 || name.rfind("ground_head.", 0) == 0;
                     });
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
