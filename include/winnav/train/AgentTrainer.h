#pragma once
/// Training, running and benchmarking of the navigation agents (models/NavAgent.h; SPEC
/// section 11) on R2R-format data of either world.
///
/// One training iteration on a batch of train instructions (TD-STP's recipe, anchors 2.5):
///  - a teacher-forcing pass: cross-entropy to the environment's teacher action (the
///    candidate on a shortest path, or stop), weighted by ilWeight (λ_IL);
///  - a sampled pass (when rlWeight > 0): A2C with γ, the TD-STP step reward
///    (eval/Reward.h, unchanged distance handled), critic loss 0.5·(R − V)², an entropy
///    bonus, returns bootstrapped from the critic for episodes cut by maxActions; STP agents
///    and every agent add the history-teacher loss (cross-entropy toward the allowed action
///    whose node is nearest the goal, stop where the agent stands nearest);
///  - STP agents: the target-cell loss (the scene cell nearest the goal) in both passes.
/// ilWeight 0 skips the teacher-forcing pass: the sampled pass's history-teacher loss is then
/// the imitation signal (student forcing, Anderson et al.'s better-generalising variant).
/// AdamW, gradient clipping, dropout and feature dropout in the model. Every `validateEvery`
/// iterations the model runs greedily on val_seen and val_unseen; best.pt is the model of
/// the best val_unseen SPL (ties: the earlier), the selection rule recorded in config.json.
///
/// A run folder holds config.json, log.jsonl (one line per validation), last.pt,
/// last.optim.pt, last.json (iteration, best SPL; written atomically, last.json last) and
/// best.pt; at the end report.json (best iteration and the scores of best.pt on both
/// validation splits). All randomness of iteration i (batch order, dropout, sampling) derives from
/// (seed, i), so the checkpoint's iteration is the whole RNG state and a resumed run repeats
/// an uninterrupted one exactly.
///
/// WIN agents read a frozen Locality Predictor run (`winnav locality train`) and one of four
/// map sources: predicted (the predictor along the agent's own trajectory), gt (the Locality
/// Map ground truth), random (random types at every cell) or random-dir (the ground-truth
/// cells in a random arrangement).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "winnav/eval/Submission.h"
#include "winnav/io/JsonReader.h"

namespace winnav::train {

struct AgentTrainConfig {
  std::string agent = "tdstp";    ///< vlnbert | win-vlnbert | tdstp | win-stp
  std::string map = "predicted";  ///< predicted | gt | random | random-dir (WIN agents)
  std::string profile = "small";  ///< small | paper
  std::string device = "cpu";     ///< cpu | cuda
  std::filesystem::path features;  ///< feature store file (.hdf5/.h5/.tsv)
  std::filesystem::path locality;  ///< Locality Predictor run folder (WIN agents)
  std::filesystem::path vocab;     ///< WordPiece vocabulary; empty: bert-base-uncased
  std::filesystem::path textWeights;  ///< converted BERT weights for the text encoder; empty: none
  int32_t iterations = 3000;
  int32_t batchSize = 8;
  int32_t validateEvery = 500;
  int32_t maxActions = 15;
  int32_t maxInstrTokens = 80;
  double lr = 3e-4;
  int32_t warmup = 0;                 ///< iterations of linear learning-rate warm-up
  double weightDecay = 0.01;
  double gradClip = 40.0;
  double ilWeight = 1.0;              ///< λ_IL
  double rlWeight = 0.0;              ///< weight of the A2C pass (0: imitation only)
  double entropyWeight = 0.01;
  double gamma = 0.9;
  double historyTeacherWeight = 0.4;  ///< STP, sampled pass
  double targetWeight = 0.1;          ///< STP target-cell loss
  double dropout = 0.1;
  double featureDropout = 0.3;
  int32_t maxTrainEpisodes = 0;       ///< 0: all train instructions, else the first N
  int32_t maxEvalEpisodes = 0;        ///< 0: all instructions of a validation split
  uint64_t seed = 0;
  int32_t threads = 1;
  /// Throws Error naming the field and value.
  void validate() const;
  io::Json toJson() const;
  /// Reads toJson()'s output; throws Error naming the file and field.
  static AgentTrainConfig fromJson(const io::Json& j, const std::string& file);
};

/// Official R2R means of one split (keys as eval::EvalReport::summary: tl, ne, sr, osr, spl,
/// ndtw, sdtw, cls), and the instruction count.
struct AgentScores {
  std::string split;
  int64_t episodes = 0;
  std::vector<std::pair<std::string, double>> summary;
  double get(const std::string& key) const;
  io::Json toJson() const;
};

struct AgentTrainReport {
  AgentTrainConfig config;  ///< the run's own (its config.json on a resume)
  int32_t bestIteration = 0;
  AgentScores valSeen, valUnseen;  ///< of best.pt
  double seconds = 0;
};

using AgentProgressFn = std::function<void(const std::string&)>;

/// Trains into `runDir` (created). With `resume`, continues the run there from last.pt (its
/// config.json wins, except that a larger config.iterations extends the run, and config.json then
/// records the new length). Throws Error for bad input, naming the file.
AgentTrainReport trainAgent(const std::filesystem::path& root, const std::filesystem::path& runDir,
                            const AgentTrainConfig& config, bool resume, const AgentProgressFn& progress = {});

/// Runs best.pt of `runDir` greedily on `split` of `root`: one prediction per instruction in
/// split order, every hop of a multi-hop move in the trajectory. `map` overrides the run's
/// map source when not empty.
std::vector<eval::Prediction> runTrainedAgent(const std::filesystem::path& root, const std::filesystem::path& runDir,
                                              const std::string& split, const std::string& map = {});

/// runTrainedAgent followed by the official metrics.
AgentScores scoreTrainedAgent(const std::filesystem::path& root, const std::filesystem::path& runDir,
                              const std::string& split, const std::string& map = {});

/// The history teacher's target during a sampled rollout (TD-STP): among the allowed actions
/// `options` (logit slot, node the action leads to), the one whose node lies furthest along
/// `referencePath`; when none is on it, the one with the smallest `distanceToGoal`. The
/// earlier option wins ties, so put stop first.
int64_t historyTeacherTarget(const std::vector<std::pair<int64_t, int32_t>>& options,
                             const std::vector<int32_t>& referencePath,
                             const std::function<double(int32_t)>& distanceToGoal);

/// `winnav bench agent`: per agent kind, the mean decision latency at batch 1 and training
/// throughput (teacher-forced episodes/s, forward + backward + AdamW) at batch 8 of the given
/// profile on synthetic inputs of R2R size (60 instruction tokens, 6 decisions, 5 candidates,
/// 36 views, features of `featureDim`), on `threads` threads.
struct AgentBenchRow {
  std::string agent;
  double stepMs = 0, trainEpisodesPerS = 0;
  int64_t parameters = 0;
};
std::vector<AgentBenchRow> benchAgents(const std::string& profile, int64_t featureDim, int32_t threads);

}  // namespace winnav::train
