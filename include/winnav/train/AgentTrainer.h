#pragma once
/// Training, running and scoring of the navigation agents (models/NavAgent.h; SPEC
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
/// AdamW with a linear warm-up and a constant, linear or cosine learning rate after it
/// (AgentTrainConfig::learningRate), gradient clipping, dropout and feature dropout in the
/// model. With config.aug, round(augRatio·batch) instructions of every iteration come from an
/// augmented file of train scans (`winnav augment`), the rest from the train split. Every `validateEvery`
/// iterations the model runs greedily on val_seen and val_unseen; best.pt is the model of
/// the best SPL on config.select's split (val_unseen by default; ties: the earlier), the
/// selection rule recorded in config.json.
///
/// A run folder holds config.json, log.jsonl (a line per iteration with its scalars under
/// "train": the loss terms, the sampled pass's train SR, episodes/s, the learning rate; and a
/// line per validation with "val_seen" and "val_unseen"), the latest checkpoint as one set
/// (checkpoints/<iteration>/ with the model and the AdamW state, last.json naming it with each
/// file's size and checksum, verified on resume; last.pt and last.optim.pt link to its files),
/// best.pt and sessions.jsonl (a line per call: iterations, seconds, processes, threads); at the end report.json (best iteration and the scores of best.pt on both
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
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "winnav/eval/Submission.h"
#include "winnav/io/JsonReader.h"
#include "winnav/train/AgentTrainConfig.h"
#include "winnav/train/Distributed.h"

namespace winnav::train {

/// Official means of one split (keys as eval::EvalReport::summary — R2R: tl, ne, sr, osr, spl,
/// ndtw, sdtw, cls; REVERIE: sr, osr, spl, rgs, rgspl, tl, then rgs_biggest and rgspl_biggest
/// of the biggest-box reference), and the instruction count.
struct AgentScores {
  std::string split;
  io::Task task = io::Task::kR2R;
  int64_t episodes = 0;
  std::vector<std::pair<std::string, double>> summary;
  double get(const std::string& key) const;
  io::Json toJson() const;
};

struct AgentTrainReport {
  AgentTrainConfig config;  ///< the run's own (its config.json on a resume)
  /// False when the run stopped at a checkpoint before config.iterations (TrainSession::
  /// maxMinutes); it then has no report.json and no scores, and --resume continues it.
  bool finished = true;
  int32_t lastIteration = 0;  ///< the iteration of last.pt
  int32_t bestIteration = 0;
  AgentScores valSeen, valUnseen;  ///< of best.pt (rank 0 of a finished run only)
  double seconds = 0;
  /// With TrainSession::profile: the wall time of this call's iterations (validation
  /// excluded), their count, and how it splits into phases (core/PhaseClock.h; exclusive
  /// seconds, in order of first use).
  double iterationSeconds = 0;
  int32_t iterationsRun = 0;
  std::vector<std::pair<std::string, double>> phases;
};

/// How this process takes part in a run and when it may stop; none of it is recorded in
/// config.json, so a resumed run may use other values.
struct TrainSession {
  bool resume = false;
  /// > 0: once this many minutes have passed, end after the current iteration with a
  /// checkpoint (last.pt, last.optim.pt, last.json), so that a later resume continues exactly.
  double maxMinutes = 0;
  /// Data-parallel ranks (Distributed.h). Each rank runs config.batchSize instructions of an
  /// iteration's worldSize·batchSize (rank r the r-th slice), the gradients are averaged over
  /// ranks before the clip and the AdamW step, so N ranks train as one process would on the
  /// union of their batches (up to float rounding, with dropout drawn per rank). Rank 0
  /// validates and writes the run folder; every rank reads last.pt on a resume.
  RankSpec ranks;
  /// Time the phases of every iteration (AgentTrainReport::phases; `winnav bench train`).
  bool profile = false;
  /// The model's shortcuts (NavAgentImpl::setShortcuts); off only to measure what they save.
  bool shortcuts = true;
};

using AgentProgressFn = std::function<void(const std::string&)>;

/// Trains into `runDir` (created). With `session.resume`, continues the run there from last.pt
/// (its config.json wins, except that a larger config.iterations extends the run, and
/// config.json then records the new length). Throws Error for bad input, naming the file.
AgentTrainReport trainAgent(const std::filesystem::path& root, const std::filesystem::path& runDir,
                            const AgentTrainConfig& config, const TrainSession& session,
                            const AgentProgressFn& progress = {});
/// One process, no time limit.
inline AgentTrainReport trainAgent(const std::filesystem::path& root, const std::filesystem::path& runDir,
                                   const AgentTrainConfig& config, bool resume,
                                   const AgentProgressFn& progress = {}) {
  TrainSession session;
  session.resume = resume;
  return trainAgent(root, runDir, config, session, progress);
}

/// What a finished run's navigation may change (`winnav agent run`); each left empty keeps the
/// run's own.
struct RunOverrides {
  std::optional<MapSource> map;  ///< the map source
  /// Another Locality Predictor run for a WIN agent: same grid, cell size and feature dimension
  /// as the run's own (Error naming both config.json files otherwise), e.g. a better predictor
  /// under an agent trained on a worse one.
  std::filesystem::path locality;
  int32_t maxEpisodes = 0;  ///< > 0: only the split's first paths, whole, up to that many instructions
  /// Must be the task the run was trained on (Error naming the run's config.json otherwise).
  std::optional<io::Task> task;
  InstructionSource instructions = InstructionSource::kAsGiven;  ///< what the agent reads
  /// A WIN agent's ε of the action fusion instead of its run's (Error naming the run's
  /// config.json for an agent without a map): ε tuned at test time, on val_seen.
  std::optional<double> roomPriorEps;
  /// REVERIE: no stop at a viewpoint where no object seen has a name or category name the
  /// instruction mentions; the agent searches on until it sees one or runs out of actions
  /// (Error naming the run's config.json for an R2R run).
  bool stopNeedsMention = false;
};

/// Runs best.pt of `runDir` greedily on `split` of `root`: one prediction per instruction in
/// split order, every hop of a multi-hop move in the trajectory, with `overrides` applied. The
/// split is of the task the run was trained on (REVERIE predictions carry predObjId). The
/// predictions keep the instructions' ids, so a replaced instruction is scored against the
/// real path.
std::vector<eval::Prediction> runTrainedAgent(const std::filesystem::path& root, const std::filesystem::path& runDir,
                                              const std::string& split, const RunOverrides& overrides = {});

/// runTrainedAgent followed by the official metrics.
AgentScores scoreTrainedAgent(const std::filesystem::path& root, const std::filesystem::path& runDir,
                              const std::string& split, std::optional<MapSource> map = {});

}  // namespace winnav::train
