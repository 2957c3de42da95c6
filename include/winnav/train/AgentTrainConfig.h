#pragma once
/// The configuration of one agent training run (`winnav train`), declared once: fields()
/// drives validation, config.json and the CLI flags. No LibTorch here.
#include <cstdint>
#include <filesystem>
#include <string>

#include "winnav/core/EnumNames.h"
#include "winnav/core/Fields.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/JsonReader.h"
#include "winnav/models/AgentKind.h"

namespace winnav::train {

/// Where a WIN agent's locality map comes from: the frozen Locality Predictor along the
/// agent's own trajectory, the Locality Map ground truth, random types at every cell, or the
/// ground-truth cells in a random arrangement (the paper's map-type ablation).
enum class MapSource { kPredicted, kGroundTruth, kRandom, kRandomDirection };
inline const NameTable<MapSource, 4>& names(MapSource) {
  static constexpr NameTable<MapSource, 4> kNames{{{MapSource::kPredicted, "predicted"},
                                                   {MapSource::kGroundTruth, "gt"},
                                                   {MapSource::kRandom, "random"},
                                                   {MapSource::kRandomDirection, "random-dir"}}};
  return kNames;
}
/// Throws Error "agent: unknown map source '<name>' (expected predicted, gt, random or random-dir)".
inline MapSource parseMapSource(const std::string& name) { return parseEnum<MapSource>(name, "agent", "map source"); }

/// What a trained agent reads when it is run (`winnav agent run --instructions`): the
/// instructions as given, none (every instruction is just [CLS] [SEP]), or another path's
/// (each instruction swapped for the one of the same number of the next path in the same scan;
/// of the next scan's first path where a scan has one path). The scores against the real paths
/// then show how much of them comes from reading the instruction (the single-modality
/// ablations of Thomason et al., 2019).
enum class InstructionSource { kAsGiven, kNone, kMismatched };
inline const NameTable<InstructionSource, 3>& names(InstructionSource) {
  static constexpr NameTable<InstructionSource, 3> kNames{{{InstructionSource::kAsGiven, "as-given"},
                                                           {InstructionSource::kNone, "none"},
                                                           {InstructionSource::kMismatched, "mismatched"}}};
  return kNames;
}
/// Throws Error "agent: unknown instruction source '<name>' (expected as-given, none or mismatched)".
inline InstructionSource parseInstructionSource(const std::string& name) {
  return parseEnum<InstructionSource>(name, "agent", "instruction source");
}

/// Model size: the small profile trains on 2 CPU cores; medium is small at twice the width;
/// paper is the paper's BERT-base shape (train/AgentProfile.h has each shape).
enum class Profile { kSmall, kMedium, kPaper };
inline const NameTable<Profile, 3>& names(Profile) {
  static constexpr NameTable<Profile, 3> kNames{
      {{Profile::kSmall, "small"}, {Profile::kMedium, "medium"}, {Profile::kPaper, "paper"}}};
  return kNames;
}

enum class Device { kCpu, kCuda };
inline const NameTable<Device, 2>& names(Device) {
  static constexpr NameTable<Device, 2> kNames{{{Device::kCpu, "cpu"}, {Device::kCuda, "cuda"}}};
  return kNames;
}

/// How the learning rate moves after the warm-up: kept, or decayed to lrFinal·lr at the last
/// iteration along a straight line or a half cosine.
enum class LrSchedule { kConstant, kLinear, kCosine };
inline const NameTable<LrSchedule, 3>& names(LrSchedule) {
  static constexpr NameTable<LrSchedule, 3> kNames{
      {{LrSchedule::kConstant, "constant"}, {LrSchedule::kLinear, "linear"}, {LrSchedule::kCosine, "cosine"}}};
  return kNames;
}

/// The validation split whose SPL chooses best.pt. val_unseen is what the results were chosen
/// by so far (the R2R codebases' habit); val_seen leaves val_unseen to be reported untouched.
enum class SelectSplit { kValUnseen, kValSeen };
inline const NameTable<SelectSplit, 2>& names(SelectSplit) {
  static constexpr NameTable<SelectSplit, 2> kNames{
      {{SelectSplit::kValUnseen, "val_unseen"}, {SelectSplit::kValSeen, "val_seen"}}};
  return kNames;
}

struct AgentTrainConfig {
  /// r2r, or reverie: REVERIE's instructions and splits, object tokens and the grounding head.
  io::Task task = io::Task::kR2R;
  models::AgentKind agent = models::AgentKind::kTdStp;
  MapSource map = MapSource::kPredicted;  ///< WIN agents
  Profile profile = Profile::kSmall;
  Device device = Device::kCpu;
  std::filesystem::path features;     ///< feature store file (.hdf5/.h5/.tsv)
  std::filesystem::path locality;     ///< Locality Predictor run folder (WIN agents)
  std::filesystem::path vocab;        ///< WordPiece vocabulary; empty: bert-base-uncased
  std::filesystem::path textWeights;  ///< BERT weights for the text encoder (TextEncoder::loadNamedWeights); empty: none
  /// A model of the same shape to start from (another run's best.pt or last.pt: fine-tuning,
  /// or pre-training on a procedural world); the optimizer starts fresh. Empty: random weights.
  std::filesystem::path init;
  int32_t iterations = 3000;
  int32_t batchSize = 8;
  int32_t validateEvery = 500;
  int32_t maxActions = 15;
  int32_t maxInstrTokens = 80;
  double lr = 3e-4;
  int32_t warmup = 0;  ///< iterations of linear learning-rate warm-up
  LrSchedule lrSchedule = LrSchedule::kConstant;
  double lrFinal = 0.1;  ///< the decayed schedules end at lrFinal·lr
  double weightDecay = 0.01;
  double gradClip = 40.0;
  double ilWeight = 1.0;  ///< λ_IL
  double rlWeight = 0.0;  ///< weight of the A2C pass (0: imitation only)
  double entropyWeight = 0.01;
  double gamma = 0.9;
  double historyTeacherWeight = 0.4;  ///< STP, sampled pass
  double targetWeight = 0.1;          ///< STP target-cell loss
  /// REVERIE: the grounding loss, cross-entropy of the object tokens to the goal object at
  /// every decision where the goal object is among them.
  double groundingWeight = 1.0;
  int32_t maxObjects = 32;  ///< REVERIE: object tokens per viewpoint, the largest boxes first
  double dropout = 0.1;
  double featureDropout = 0.3;
  /// WIN agents: ε of the action fusion, probabilities × (ε + q(a)); larger ε, weaker map.
  double roomPriorEps = 0.1;
  /// WIN agents, training passes only: the probability that an episode's map is blank (every
  /// cell unknown, all zeros, as a ground-truth cell nobody labelled), drawn per episode. The
  /// fusion is then neutral and the agent navigates from the views alone, so it cannot come to
  /// depend on what a predicted map gets wrong. Validation and `agent run` never blank a map.
  double mapDropout = 0;
  int32_t maxTrainEpisodes = 0;  ///< 0: all train instructions, else the first N (whole paths)
  /// Augmented file of the run's task (`winnav augment --task`: R2R paths, or REVERIE items with
  /// their goal objects) over train scans of the root; empty: none. Each iteration then takes
  /// round(augRatio·batch) of its instructions from it, the rest from the train split.
  std::filesystem::path aug;
  double augRatio = 0.5;
  int32_t maxEvalEpisodes = 0;   ///< 0: all instructions of a validation split
  /// best.pt is the model of the best SPL on this split over the validations (ties: the earlier).
  SelectSplit select = SelectSplit::kValUnseen;
  uint64_t seed = 0;
  int32_t threads = 1;

  /// Every field once: its JSON name, help, CLI flag and range. `features` has no flag of its
  /// own (the CLI resolves NAME to ROOT/features/NAME.hdf5).
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("task", "r2r | reverie").flag("--task").addedLater(), c.task);
    visit(Field("agent", "agent kind").flag("--agent"), c.agent);
    visit(Field("map", "where a WIN agent's locality map comes from").flag("--map"), c.map);
    visit(Field("profile", "model size: small (128-d), medium (256-d) or paper (BERT-base text encoder)").flag("--profile"), c.profile);
    visit(Field("device", "LibTorch device").flag("--device"), c.device);
    visit(Field("features", "feature file"), c.features);
    visit(Field("locality", "Locality Predictor run folder (WIN agents)").flag("--locality"), c.locality);
    visit(Field("vocab", "WordPiece vocabulary (default: bert-base-uncased)").flag("--vocab"), c.vocab);
    visit(Field("textWeights",
                "BERT weights for the text encoder: a Hugging Face pytorch_model.bin (any torch.save state dict "
                "under its names) or a TorchScript archive of named tensors")
              .flag("--text-weights"),
          c.textWeights);
    visit(Field("init", "start from this model (a run's best.pt or last.pt; the optimizer starts fresh)")
              .flag("--init")
              .addedLater(),
          c.init);
    visit(Field("iterations", "training iterations").flag("--iterations").atLeast(1), c.iterations);
    visit(Field("batchSize", "instructions per iteration").flag("--batch").atLeast(1), c.batchSize);
    visit(Field("validateEvery", "iterations between validations").flag("--validate-every").atLeast(1),
          c.validateEvery);
    visit(Field("maxActions", "decisions per episode").flag("--max-actions").in(1, 100), c.maxActions);
    visit(Field("maxInstrTokens", "instruction tokens kept").flag("--max-instr-tokens").in(2, 512), c.maxInstrTokens);
    visit(Field("lr", "AdamW learning rate").flag("--lr").above(0), c.lr);
    visit(Field("warmup", "iterations of linear learning-rate warm-up").flag("--warmup").atLeast(0), c.warmup);
    visit(Field("lrSchedule", "learning rate after the warm-up: constant, or decayed to lr-final x lr")
              .flag("--lr-schedule")
              .addedLater(),
          c.lrSchedule);
    visit(Field("lrFinal", "the decayed schedules' last learning rate, as a fraction of lr")
              .flag("--lr-final")
              .in(0, 1)
              .addedLater(),
          c.lrFinal);
    visit(Field("weightDecay", "AdamW weight decay").flag("--weight-decay").atLeast(0), c.weightDecay);
    visit(Field("gradClip", "maximum gradient norm").flag("--grad-clip").above(0), c.gradClip);
    visit(Field("ilWeight", "lambda_IL").flag("--il-weight").atLeast(0), c.ilWeight);
    visit(Field("rlWeight", "weight of the A2C pass (0: imitation only)").flag("--rl-weight").atLeast(0), c.rlWeight);
    visit(Field("entropyWeight", "A2C entropy bonus").flag("--entropy-weight").atLeast(0), c.entropyWeight);
    visit(Field("gamma", "A2C discount").flag("--gamma").in(0, 1), c.gamma);
    visit(Field("historyTeacherWeight", "history-teacher loss on sampled rollouts (with --il-weight 0: student forcing)")
              .flag("--teacher-weight")
              .atLeast(0),
          c.historyTeacherWeight);
    visit(Field("targetWeight", "STP target-cell loss").flag("--target-weight").atLeast(0), c.targetWeight);
    visit(Field("groundingWeight", "REVERIE grounding loss").flag("--grounding-weight").atLeast(0).addedLater(),
          c.groundingWeight);
    visit(Field("maxObjects", "REVERIE object tokens per viewpoint (largest boxes first)")
              .flag("--max-objects")
              .in(1, 200)
              .addedLater(),
          c.maxObjects);
    visit(Field("dropout", "dropout in the model").flag("--dropout").inOpen(0, 1), c.dropout);
    visit(Field("featureDropout", "dropout on the view features").flag("--feature-dropout").inOpen(0, 1),
          c.featureDropout);
    visit(Field("roomPriorEps", "WIN agents: epsilon of the action fusion, probabilities x (epsilon + q(a))")
              .flag("--room-prior-eps")
              .above(0)
              .atMost(100)
              .addedLater(),
          c.roomPriorEps);
    visit(Field("mapDropout", "WIN agents: probability that a training episode's map is blank (all cells unknown)")
              .flag("--map-dropout")
              .atLeast(0)
              .below(1)
              .addedLater(),
          c.mapDropout);
    visit(Field("maxTrainEpisodes", "use the first train paths up to N instructions (whole paths: a few more)")
              .flag("--max-train")
              .atLeast(0),
          c.maxTrainEpisodes);
    visit(Field("aug", "augmented file of train scans, of the run's task (winnav augment --task)").flag("--aug").addedLater(), c.aug);
    visit(Field("augRatio", "share of each batch taken from --aug").flag("--aug-ratio").in(0, 1).addedLater(),
          c.augRatio);
    visit(Field("maxEvalEpisodes", "validate on the first paths up to N instructions (whole paths)")
              .flag("--max-eval")
              .atLeast(0),
          c.maxEvalEpisodes);
    visit(Field("select", "the validation split whose SPL chooses best.pt (ties: the earlier validation)")
              .flag("--select")
              .addedLater(),
          c.select);
    visit(Field("seed", "random seed").flag("--seed"), c.seed);
    visit(Field("threads", "LibTorch threads").flag("--threads").atLeast(1), c.threads);
  }

  /// The learning rate of iteration `iteration` (1-based): the warm-up's linear ramp, then
  /// the schedule over the remaining iterations.
  double learningRate(int32_t iteration) const;
  /// Instructions of an iteration's `perIteration` taken from the augmented file.
  int32_t augmentedPerIteration(int32_t perIteration) const;

  /// Throws Error naming the field and value.
  void validate() const;
  io::Json toJson() const;
  /// Reads toJson()'s output; throws Error naming the file and field.
  static AgentTrainConfig fromJson(const io::Json& j, const std::string& file);
};

}  // namespace winnav::train
