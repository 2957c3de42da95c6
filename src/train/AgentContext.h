#pragma once
// Internal to winnav_train: everything an agent rollout reads, shared by training, running and
// scoring — the run's config, the feature store, the tokenizer, the frozen Locality Predictor
// and (gt / random-dir maps) the Locality Map ground truth — and one split with its tokenized
// instructions and instructed room types.
#include <torch/torch.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "LocalityRun.h"
#include "winnav/eval/TaskData.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/knowledge/LocalityMap.h"
#include "winnav/knowledge/LocalityMapTable.h"
#include "winnav/models/NavAgent.h"
#include "winnav/text/Tokenizer.h"
#include "winnav/train/AgentTrainer.h"

namespace winnav::train::detail {

/// What an object token needs of one REVERIE object beyond its box.
struct ObjectWords {
  int32_t category = 0;               ///< mpcat40 index (features/ObjectCategories.h)
  std::vector<int64_t> nameIds;       ///< the name's first word pieces, without [CLS]/[SEP]
  std::vector<int64_t> categoryIds;   ///< the word pieces of its mpcat40 name ("chest of drawers")
};
/// Word pieces of an object name kept per token.
constexpr int64_t kObjectNamePieces = 4;

/// One split with what the rollouts need per instruction.
struct AgentSplit {
  eval::TaskData task;
  /// REVERIE: per scan index, objId → its category and name pieces (every object the split's
  /// viewpoints see).
  std::vector<std::unordered_map<int64_t, ObjectWords>> objectWords;
  std::vector<std::vector<int64_t>> ids;  ///< WordPiece ids with [CLS]/[SEP]
  std::vector<int32_t> roomType;          ///< instructed room type, or a negative value for none
  /// Episodes [firstAugmented, size) come from the run's augmented file (train only).
  size_t firstAugmented = 0;
  size_t numAugmented() const { return task.episodes.size() - firstAugmented; }
};

struct AgentContext {
  AgentTrainConfig config;
  std::filesystem::path root;
  std::unique_ptr<features::InMemoryStore> store;
  std::optional<text::WordPieceTokenizer> tokenizer;
  mutable std::optional<FrozenPredictor> predictor;  ///< WIN agents; stepping a module is not const
  std::optional<knowledge::LocalityMapTable> table;  ///< gt / random-dir maps
  knowledge::LocalityMapConfig mapConfig;            ///< the predictor's grid
  torch::Device device{torch::kCPU};
  /// Greedy REVERIE runs only (agent run --stop-needs-mention): the stop is no action at a
  /// viewpoint where no object seen has a name the instruction mentions (maskStopsWithoutMention).
  /// A decoding choice, not saved with the run.
  bool stopNeedsMention = false;
};

/// Validates `config` and loads what it names; throws Error naming the missing file or field.
AgentContext loadAgentContext(const std::filesystem::path& root, const AgentTrainConfig& config,
                              const AgentProgressFn& progress);
/// The split `split` of the context's task and root, tokenized (REVERIE: objectWords too); maxEpisodes > 0 keeps whole paths
/// up to that many instructions.
AgentSplit loadAgentSplit(const AgentContext& c, const std::string& split, int32_t maxEpisodes);
/// Replaces the instructions of `d` as `source` says (InstructionSource): their token ids and
/// instructed room types (REVERIE's object tokens read the ids, so they follow). Throws Error
/// for kMismatched on a split of one path.
void replaceInstructions(const AgentContext& c, AgentSplit& d, InstructionSource source);
/// The train split as above, followed by the instructions of config.aug when it names a file.
/// Throws Error naming the augmented file, entry and scan when an entry is not on a train scan.
AgentSplit loadTrainSplit(const AgentContext& c);
/// The instructions (indices into train) of this rank's part of iteration `iteration`'s batch
/// of P = worldSize·batchSize: its first A = config.augmentedPerIteration(P) slots are the next
/// A of per-epoch seeded permutations of the augmented instructions, the other P − A the next
/// of the train split's; rank r gets slots [r·batchSize, (r + 1)·batchSize). Everything
/// derives from (seed, iteration), so a resumed run draws the same batches.
std::vector<size_t> iterationBatch(int32_t iteration, const AgentTrainConfig& config, const AgentSplit& train,
                                   const RankSpec& ranks);
/// The network shape the context's config and store call for.
models::NavAgentOptions agentOptions(const AgentContext& c);
/// A network of that shape with the weights of `file`, on the context's device.
models::NavAgent loadAgentModel(const AgentContext& c, const std::filesystem::path& file);

/// The weights of `file` (--init: a run's best.pt or last.pt) copied into `net` by name. Every
/// tensor of the file must exist in `net` with its shape; `net` may have more only where they
/// are REVERIE's object parameters (obj_*, ground_head.*), so that an R2R model can start a
/// REVERIE one (those stay at their initial values). Throws Error naming the file and tensor.
void loadInitialModel(models::NavAgent& net, const std::filesystem::path& file);

/// config.json of an agent run folder.
struct AgentRunConfig {
  AgentTrainConfig config;
  std::filesystem::path data;
  io::Json json;  ///< the whole file
};
AgentRunConfig readAgentRunConfig(const std::filesystem::path& runDir);

}  // namespace winnav::train::detail
