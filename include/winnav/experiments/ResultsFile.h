#pragma once
/// The results files under docs/results/ (`winnav results`): one JSON file per experiment,
/// collected from agent run folders, and the README tables generated from them.
///
/// A file is {"experiment", "caption", "rows": [...]} with one row per label × agent × map ×
/// grid × world × split:
///   {"label", "world": "mp3d"|"procedural", "task": "r2r"|"reverie", "split", "agent", "map", "grid",
///    "iterations", "seeds": [...], "sr": {"mean", "std", "values"}, "spl", "ne", "ndtw" (REVERIE:
///    "sr", "osr", "spl", "rgs", "rgspl", and "rgs_biggest", "rgspl_biggest": the same
///    trajectories grounded by the biggest box, where every seed recorded them),
///    "minutes", "cores", "recipe": {...}, "runs": [run folders], "scores_from": [...]}
/// Runs that share label, agent, map, grid, world and iterations are the seeds of one row;
/// std is the sample std (0 for one seed); minutes is the mean over seeds of each run's
/// summed training sessions, cores the most any of them used (processes × threads).
///
/// A Locality Predictor file (`results collect --locality`) has rows of "task": "locality":
///   {"label", "world" (scored on), "task", "split", "grid", "labels" (ground-truth rule),
///    "train_world", "epochs", "init", "seeds", "accuracy", "hidden_accuracy", "miou",
///    "prior_miou", "visible_miou" (each {"mean", "std", "values"}, percent), "minutes",
///    "cores", "runs", "scores_from": [eval files]}.
///
/// A README block between `<!-- results:NAME -->` and `<!-- /results:NAME -->` holds the
/// Markdown table of docs/results/NAME.json; updateReadmeTables rewrites every block.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "winnav/io/JsonReader.h"
#include "winnav/train/AgentTrainer.h"

namespace winnav::experiments {

/// Which validation of an agent run a results row scores.
enum class RunScores {
  /// best.pt as the run chose it (report.json; a run that has not finished: its best
  /// validation so far by the same rule, config.json's "select").
  kBest,
  /// The validation of the best val_seen SPL (log.jsonl; ties: the earlier): what best.pt
  /// would have been had val_unseen played no part in the choice.
  kBestValSeen,
  kLast,  ///< the last validation (log.jsonl): no choice at all
};

/// One trained agent run as a results row sees it.
struct RunRecord {
  std::filesystem::path dir;
  std::string label;        ///< the row's name ("TD-STP + RL")
  std::string world;        ///< "mp3d" or "procedural" (the data root has world.json)
  io::Task task = io::Task::kR2R;
  std::string agent, map;   ///< CLI names; map "none" for agents without a locality map
  int32_t grid = 0;         ///< the locality map's grid (0: none)
  int32_t iterations = 0;   ///< of the run's last checkpoint
  uint64_t seed = 0;
  double minutes = 0;       ///< summed sessions (sessions.jsonl, plus log.jsonl's seconds for iterations
                            ///< no session line covers; else report.json's seconds)
  int32_t cores = 0;        ///< processes × threads, the most of any session
  train::AgentScores valSeen, valUnseen;
  RunScores scores = RunScores::kBest;
  /// "report.json" (best.pt of a finished run) or "log.jsonl@<iteration>" (the best
  /// validation of a run that has not finished), "log.jsonl@<iteration> (best val_seen SPL)"
  /// or "log.jsonl@<iteration> (last validation)".
  std::string scoresFrom;
  io::Json recipe;          ///< the training recipe: weights, augmentation, schedule, init
};

/// One scored Locality Predictor as a results row sees it: a `winnav locality eval --json`
/// file (its scores, its run, the data root it scored and the ground-truth rule) and the run's
/// config.json and log.jsonl.
struct LocalityRecord {
  std::filesystem::path evalFile, run, init;
  std::string label;
  std::string world, trainWorld;  ///< "mp3d" or "procedural": scored on, trained on
  std::string split, labels;
  int32_t grid = 0, epochs = 0;   ///< epochs: lines of log.jsonl
  uint64_t seed = 0;
  double minutes = 0;             ///< the epochs' summed seconds
  int32_t cores = 0;              ///< the run's LibTorch threads
  double accuracy = 0, hiddenAccuracy = 0, miou = 0, priorMiou = 0, visibleMiou = 0;  ///< percent
};

/// Throws Error naming the file and field when the eval file or its run's files are missing or
/// malformed.
LocalityRecord readLocalityRecord(const std::filesystem::path& evalFile, const std::string& label);

/// The results file of scored predictors: records sharing label, split, grid, world and label
/// rule are the seeds of one row.
io::Json localityResultsJson(const std::string& experiment, const std::string& caption,
                             const std::vector<LocalityRecord>& records);

/// The JSON values of a .jsonl file (log.jsonl, sessions.jsonl), one per non-empty line, each
/// line bounded in length; an absent file gives none. Throws Error naming the file and line of
/// a value that is not JSON.
std::vector<io::Json> jsonLines(const std::filesystem::path& file);

/// Reads config.json, last.json, sessions.jsonl and report.json (or log.jsonl) of `run`, its
/// scores from the validation `scores` names. Throws Error naming the file and field when one
/// is missing or malformed, or log.jsonl when it has no validation.
RunRecord readRunRecord(const std::filesystem::path& run, const std::string& label,
                        RunScores scores = RunScores::kBest);

/// `record` with its scores taken from one `winnav eval --json` file per split instead: the
/// run's best.pt navigated again under overrides (another map, predictor or fusion ε, with
/// `agent run`). scoresFrom names the two files. A non-empty `map` (predicted, gt, random or
/// random-dir: what `agent run --map` was given) becomes the record's map, so that a map
/// ablation's rows say which map they scored. Throws Error naming a file that is malformed or
/// scores another split or task, an unknown map, or a map given for an agent that reads none.
RunRecord rescoredRunRecord(RunRecord record, const std::filesystem::path& valSeenEval,
                            const std::filesystem::path& valUnseenEval, const std::string& map = "");

/// The results file of `runs` (rows in first-appearance order, val_seen before val_unseen).
/// Throws Error naming the label of a row whose seeds were scored at different validations
/// (RunScores).
io::Json resultsJson(const std::string& experiment, const std::string& caption, const std::vector<RunRecord>& runs);

/// `fresh` with the rows of `previous` (an earlier version of the same results file) whose label
/// no row of `fresh` has put first, in their order: runs whose folders are gone keep their rows
/// while new ones are added; a label collected again replaces all its old rows. Throws Error
/// naming `previousFile` when its rows are not an array of objects with a label, or when it
/// belongs to another experiment or task.
io::Json keepPreviousRows(const io::Json& previous, const std::string& previousFile, io::Json fresh);

/// One row (or, without a split, the rows of every split) of another results file, for a table
/// that gathers rows of several files (the README's headline table).
struct RowPick {
  std::string from;   ///< the results file's name: `resultsDir`/FROM.json
  std::string label;  ///< the rows' label there
  std::string split;  ///< "val_seen", "val_unseen", or empty for both
};

/// A results file whose rows are copies of the picked rows, in the picks' order, each with "from":
/// FROM added; checkPickedRows keeps it in step with its sources. Throws Error naming the file
/// and label of a pick that matches no row (with the labels the file has), a pick that repeats
/// a row, or rows of different tasks.
io::Json pickedResultsJson(const std::string& experiment, const std::string& caption,
                           const std::filesystem::path& resultsDir, const std::vector<RowPick>& picks);

/// Throws Error naming `file`, the row and its source when a row with "from" is no longer the
/// same as its source's row of that label and split (the source was collected again): a gathered
/// table never shows numbers its files have since replaced.
void checkPickedRows(const io::Json& results, const std::string& file, const std::filesystem::path& resultsDir);

/// The Markdown table of a results file: label, split, iterations, seeds, SR, SPL, NE, nDTW
/// (REVERIE files: SR, OSR, SPL, RGS, RGSPL and the biggest box's RGS; Locality Predictor
/// files: grid, epochs, accuracy, hidden accuracy, mIoU and the references' mIoU), minutes and
/// cores ("-" where the runs recorded no sessions), mean ± std where there are several seeds,
/// preceded by its caption.
/// Throws Error naming `file` and the field of a malformed row.
std::string resultsMarkdown(const io::Json& results, const std::string& file);

struct ReadmeUpdate {
  int32_t blocks = 0;               ///< results blocks found
  std::vector<std::string> stale;   ///< names of blocks whose text differed from their file
};

/// Regenerates every results block of `readme` from `resultsDir`/NAME.json; writes the file
/// only when `write` and something changed. Throws Error naming the README and the block for
/// an unclosed block or a missing results file, and checkPickedRows's error for a block of
/// gathered rows whose sources have changed.
ReadmeUpdate updateReadmeTables(const std::filesystem::path& readme, const std::filesystem::path& resultsDir,
                                bool write);

/// Learning curves of an agent run: val_unseen SR (left axis) and the training loss (right)
/// at each validation of log.jsonl, as a PNG. Throws Error naming log.jsonl when it has no
/// validation.
void drawRunCurves(const std::filesystem::path& run, const std::filesystem::path& png);

}  // namespace winnav::experiments
