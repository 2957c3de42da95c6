#pragma once
// Internal to winnav_train: the run folder every trainer writes, in one place. A run folder
// holds config.json (what rebuilds the run), log.jsonl (one JSON line per validation or
// epoch), sessions.jsonl (one line per training call: iterations, seconds, processes), the
// latest checkpoint and the best model as best.pt. Every file is written atomically (a
// temporary file, then a rename), so a kill never leaves a half-written file under the real
// name.
//
// The latest checkpoint is one set, whatever moment a kill or a full disk strikes: the model
// and the optimizer are written into checkpoints/.<tag>.tmp/, synced, and that folder is
// renamed to checkpoints/<tag>/; then last.json — the trainer's state plus the set's folder
// and each file's size and FNV-1a 64 checksum — replaces the old one; only then are
// last.pt / last.optim.pt (hard links to the set's files, for --init and for people) updated
// and older sets removed. last.json therefore always names a complete set, and loadLast
// verifies it before trusting it. Run folders from before the sets (no "checkpoint" in
// last.json) load last.pt / last.optim.pt as they are.
#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <utility>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/io/JsonReader.h"

namespace winnav::train::detail {

/// The bytes torch::save writes for a module or optimizer; Error naming `file` (the file they
/// are meant for) when LibTorch cannot serialize it. Made in memory and written by winnav's
/// writers: LibTorch's file writer, on a failed write, throws again from its destructor and so
/// aborts the process.
template <typename T>
std::string torchBytes(const T& object, const std::filesystem::path& file) {
  std::ostringstream bytes;
  try {
    torch::save(object, bytes);
  } catch (const std::exception& e) {
    fail(file.string(), ": cannot serialize: ", e.what());
  }
  return bytes.str();
}

/// A module or optimizer, via torch::save, atomically (writeFileAtomically). Throws Error
/// naming the file when it cannot be written (e.g. a full disk); the old file is kept.
template <typename T>
void atomicTorchSave(const T& object, const std::filesystem::path& file) {
  writeFileAtomically(file, torchBytes(object, file));
}

/// Where a checkpoint's files are being written (a test kills the process at each of them).
enum class CheckpointStep { kModelWritten, kOptimizerWritten, kSetInPlace, kStateWritten, kLinksUpdated };
/// Called after each step of every checkpoint written in this process, with its tag; tests
/// only (the kill -9 test). Empty by default.
void setCheckpointHook(std::function<void(CheckpointStep, int64_t tag)> hook);

class RunFolder {
 public:
  explicit RunFolder(std::filesystem::path dir) : dir_(std::move(dir)) {}
  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path file(const std::string& name) const { return dir_ / name; }

  /// A fresh run: creates the folder, writes config.json (`config`, indented) and empties
  /// log.jsonl.
  void start(const io::Json& config) const;
  /// config.json; throws "<dir>/config.json: missing (<hint>)" where there is none.
  io::Json readConfig(const std::string& hint) const;
  /// config.json and its "train" object read as a `Config` (Config::fromJson names the file
  /// and field on error); throws "<dir>/config.json: missing (<hint>)" where there is none.
  template <typename Config>
  std::pair<Config, io::Json> readTrainConfig(const std::string& hint) const {
    io::Json j = readConfig(hint);
    const std::string f = file("config.json").string();
    Config config = Config::fromJson(io::requireField(j, "train", io::JsonWhere(f)), f);
    return {std::move(config), std::move(j)};
  }
  /// Rewrites config.json (a resumed run that records a new length).
  void rewriteConfig(const io::Json& config) const;
  /// last.json; throws "<dir>/last.json: missing (nothing to resume: the run never checkpointed)".
  io::Json readLast() const;
  /// One line of log.jsonl.
  void appendLog(const io::Json& line) const { appendLine("log.jsonl", line); }
  /// One line of sessions.jsonl: what one call of the trainer ran, on how many processes and
  /// threads, and for how long (a run's minutes and cores are the sum and the maximum).
  void appendSession(const io::Json& line) const { appendLine("sessions.jsonl", line); }

  /// The latest checkpoint, as one set (see above): `tag` is the iteration or epoch it holds,
  /// `state` the trainer's own fields of last.json. Throws Error naming the file that could
  /// not be written; the previous checkpoint then stays the latest.
  template <typename Net, typename Optimizer>
  void saveLast(const Net& net, const Optimizer& optimizer, const io::Json& state, int64_t tag) const {
    const std::filesystem::path staging = beginCheckpoint(tag);
    writeCheckpointPart(net, staging / kModelFile, tag, CheckpointStep::kModelWritten);
    writeCheckpointPart(optimizer, staging / kOptimizerFile, tag, CheckpointStep::kOptimizerWritten);
    commitCheckpoint(staging, tag, state);
  }
  template <typename Net>
  void saveBest(const Net& net) const {
    atomicTorchSave(net, file("best.pt"));
  }
  /// Loads the model and optimizer of the set last.json names, after checking their sizes
  /// and checksums; throws Error naming the damaged or unreadable file.
  template <typename Net, typename Optimizer>
  void loadLast(Net& net, Optimizer& optimizer) const {
    const auto [model, optim] = verifiedCheckpoint(readLast());
    loadFile(net, model, "checkpoint's model");
    loadFile(optimizer, optim, "checkpoint's optimizer state");
  }
  /// Drops the lines of log.jsonl whose `key` (e.g. "iteration") is above `value`: a run
  /// resumed from its checkpoint at `value` logs those again.
  void rewindLog(const std::string& key, int64_t value) const;
  /// Loads the model `name` (e.g. "best.pt"); throws "<file>: missing (<hint>)" or
  /// "<file>: cannot load the <what>: ...".
  template <typename Net>
  void loadModel(Net& net, const std::string& name, const std::string& what, const std::string& hint) const {
    const std::filesystem::path f = file(name);
    WINNAV_CHECK(std::filesystem::exists(f), f.string(), ": missing (", hint, ")");
    loadFile(net, f, what);
  }

 private:
  static constexpr const char* kModelFile = "model.pt";
  static constexpr const char* kOptimizerFile = "optim.pt";
  template <typename T>
  static void loadFile(T& object, const std::filesystem::path& f, const std::string& what) {
    try {
      torch::load(object, f.string());
    } catch (const c10::Error& e) {
      throw Error(f.string() + ": cannot load the " + what + ": " + e.what_without_backtrace());
    }
  }
  template <typename T>
  static void writeCheckpointPart(const T& object, const std::filesystem::path& f, int64_t tag, CheckpointStep step) {
    // A part that cannot be written drops the whole staging set.
    try {
      writeFileSynced(f, torchBytes(object, f));
    } catch (const Error& e) {
      std::error_code ec;
      std::filesystem::remove_all(f.parent_path(), ec);
      fail(e.what(), "; the previous checkpoint stays the latest");
    }
    checkpointStepDone(step, tag);
  }
  static void checkpointStepDone(CheckpointStep step, int64_t tag);
  /// A fresh, empty checkpoints/.<tag>.tmp/.
  std::filesystem::path beginCheckpoint(int64_t tag) const;
  void commitCheckpoint(const std::filesystem::path& staging, int64_t tag, const io::Json& state) const;
  /// The model and optimizer files of `last`, verified.
  std::pair<std::filesystem::path, std::filesystem::path> verifiedCheckpoint(const io::Json& last) const;
  void appendLine(const std::string& name, const io::Json& line) const;
  std::filesystem::path dir_;
};

/// --init: copies the tensors of `file` (a run's best.pt or last.pt) into `net` by name. Every
/// tensor of the file needs a place of the same shape in `net`, and every tensor of `net` must
/// come from the file unless `mayBeMissing(name)`; the optimizer starts fresh. Throws Error
/// naming the file and the tensor; `needs` says what a matching run shares (e.g. "a run of the
/// same agent kind and profile") and `what` names the model ("agent", "predictor").
void loadInitialWeights(torch::nn::Module& net, const std::filesystem::path& file, const std::string& what,
                        const std::string& needs, const std::function<bool(const std::string&)>& mayBeMissing = {});

}  // namespace winnav::train::detail
