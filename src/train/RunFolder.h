#pragma once
// Internal to winnav_train: the run folder every trainer writes, in one place. A run folder
// holds config.json (what rebuilds the run), log.jsonl (one JSON line per validation or
// epoch), sessions.jsonl (one line per training call: iterations, seconds, processes), the
// latest checkpoint as last.pt / last.optim.pt / last.json and the best model as
// best.pt. Every file is written atomically (a temporary file, then a rename), so a kill never
// leaves a half-written file under the real name; last.json is written last, so it names a
// complete checkpoint.
#include <torch/torch.h>

#include <filesystem>
#include <string>
#include <utility>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/io/JsonReader.h"

namespace winnav::train::detail {

/// A module or optimizer, via torch::save, atomically.
template <typename T>
void atomicTorchSave(const T& object, const std::filesystem::path& file) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  torch::save(object, tmp.string());
  std::filesystem::rename(tmp, file);
}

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

  /// The latest checkpoint: last.pt, last.optim.pt, then last.json (`state`, one line).
  template <typename Net, typename Optimizer>
  void saveLast(const Net& net, const Optimizer& optimizer, const io::Json& state) const {
    atomicTorchSave(net, file("last.pt"));
    atomicTorchSave(optimizer, file("last.optim.pt"));
    writeFileAtomically(file("last.json"), state.dump() + "\n");
  }
  template <typename Net>
  void saveBest(const Net& net) const {
    atomicTorchSave(net, file("best.pt"));
  }
  /// Loads last.pt and last.optim.pt; throws Error naming last.pt when they cannot be read.
  template <typename Net, typename Optimizer>
  void loadLast(Net& net, Optimizer& optimizer) const {
    try {
      torch::load(net, file("last.pt").string());
      torch::load(optimizer, file("last.optim.pt").string());
    } catch (const c10::Error& e) {
      throw Error(file("last.pt").string() + ": cannot load the checkpoint: " + e.what_without_backtrace());
    }
  }
  /// Loads the model `name` (e.g. "best.pt"); throws "<file>: missing (<hint>)" or
  /// "<file>: cannot load the <what>: ...".
  template <typename Net>
  void loadModel(Net& net, const std::string& name, const std::string& what, const std::string& hint) const {
    const std::filesystem::path f = file(name);
    WINNAV_CHECK(std::filesystem::exists(f), f.string(), ": missing (", hint, ")");
    try {
      torch::load(net, f.string());
    } catch (const c10::Error& e) {
      throw Error(f.string() + ": cannot load the " + what + ": " + e.what_without_backtrace());
    }
  }

 private:
  void appendLine(const std::string& name, const io::Json& line) const;
  std::filesystem::path dir_;
};

}  // namespace winnav::train::detail
