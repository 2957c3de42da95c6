#include "RunFolder.h"

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "winnav/models/StateDict.h"

namespace winnav::train::detail {
namespace fs = std::filesystem;

namespace {

std::function<void(CheckpointStep, int64_t)>& checkpointHook() {
  static std::function<void(CheckpointStep, int64_t)> hook;
  return hook;
}

// Size and FNV-1a 64 of a file, as last.json records them.
io::Json digest(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  WINNAV_CHECK(in.good(), f.string(), ": cannot open to check it");
  uint64_t hash = 0xcbf29ce484222325ull, bytes = 0;
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      hash ^= static_cast<unsigned char>(buffer[static_cast<size_t>(i)]);
      hash *= 0x100000001b3ull;
    }
    bytes += static_cast<uint64_t>(n);
  }
  WINNAV_CHECK(in.eof(), f.string(), ": read failed while checking it");
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016" PRIx64, hash);
  return io::Json{{"bytes", bytes}, {"fnv1a64", hex}};
}

// A hard link to `target` at `link` (a copy where the file system has no hard links), replacing
// whatever `link` was in one rename.
void pointAt(const fs::path& link, const fs::path& target) {
  const fs::path tmp = link.string() + ".tmp";
  std::error_code ec;
  fs::remove(tmp, ec);
  fs::create_hard_link(target, tmp, ec);
  if (ec) {
    ec.clear();
    fs::copy_file(target, tmp, fs::copy_options::overwrite_existing, ec);
  }
  if (!ec) fs::rename(tmp, link, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    fail(link.string(), ": cannot point it at ", target.string(), ": ", ec.message(), " (disk full?)");
  }
}

std::string tagName(int64_t tag) { return std::to_string(tag); }

}  // namespace

void setCheckpointHook(std::function<void(CheckpointStep, int64_t)> hook) { checkpointHook() = std::move(hook); }

void RunFolder::checkpointStepDone(CheckpointStep step, int64_t tag) {
  if (checkpointHook()) checkpointHook()(step, tag);
}

void RunFolder::start(const io::Json& config) const {
  fs::create_directories(dir_);
  writeFileAtomically(file("config.json"), config.dump(1) + "\n");
  writeFileAtomically(file("log.jsonl"), "");
  writeFileAtomically(file("sessions.jsonl"), "");
}

io::Json RunFolder::readConfig(const std::string& hint) const {
  const fs::path f = file("config.json");
  WINNAV_CHECK(fs::exists(f), f.string(), ": missing (", hint, ")");
  return io::readJsonFile(f);
}

void RunFolder::rewriteConfig(const io::Json& config) const {
  writeFileAtomically(file("config.json"), config.dump(1) + "\n");
}

io::Json RunFolder::readLast() const {
  const fs::path f = file("last.json");
  WINNAV_CHECK(fs::exists(f), f.string(), ": missing (nothing to resume: the run never checkpointed)");
  return io::readJsonFile(f);
}

fs::path RunFolder::beginCheckpoint(int64_t tag) const {
  const fs::path staging = file("checkpoints") / ("." + tagName(tag) + ".tmp");
  fs::remove_all(staging);  // a set a kill left half-written
  fs::create_directories(staging);
  return staging;
}

void RunFolder::commitCheckpoint(const fs::path& staging, int64_t tag, const io::Json& state) const {
  const fs::path sets = file("checkpoints"), final = sets / tagName(tag);
  const std::string relative = "checkpoints/" + tagName(tag);
  io::Json last = state;
  last["checkpoint"] = io::Json{{"dir", relative},
                                {"model", digest(staging / kModelFile)},
                                {"optimizer", digest(staging / kOptimizerFile)}};
  // A folder of this tag that last.json does not name is left from a kill: replace it.
  if (fs::exists(file("last.json"))) {
    const io::Json current = readLast();
    WINNAV_CHECK(!(current.contains("checkpoint") && current["checkpoint"].value("dir", "") == relative),
                 file("last.json").string(), ": already names ", relative, "; a checkpoint is not written twice");
  }
  fs::remove_all(final);
  fs::rename(staging, final);
  syncFile(sets);
  checkpointStepDone(CheckpointStep::kSetInPlace, tag);
  writeFileAtomically(file("last.json"), last.dump() + "\n");
  checkpointStepDone(CheckpointStep::kStateWritten, tag);
  pointAt(file("last.pt"), final / kModelFile);
  pointAt(file("last.optim.pt"), final / kOptimizerFile);
  checkpointStepDone(CheckpointStep::kLinksUpdated, tag);
  for (const fs::directory_entry& e : fs::directory_iterator(sets)) {
    if (e.path().filename() != tagName(tag)) fs::remove_all(e.path());
  }
}

std::pair<fs::path, fs::path> RunFolder::verifiedCheckpoint(const io::Json& last) const {
  const std::string lastFile = file("last.json").string();
  if (!last.is_object() || !last.contains("checkpoint")) {  // a run folder from before the sets
    for (const char* name : {"last.pt", "last.optim.pt"}) {
      WINNAV_CHECK(fs::exists(file(name)), file(name).string(), ": missing (", lastFile, " names no other checkpoint)");
    }
    return {file("last.pt"), file("last.optim.pt")};
  }
  const io::JsonWhere where = io::JsonWhere(lastFile).field("checkpoint");
  const io::Json& set = io::asObject(last.at("checkpoint"), where);
  const std::string dir = io::asString(io::requireField(set, "dir", where), where.field("dir"));
  const fs::path rel(dir);
  WINNAV_CHECK(rel.is_relative() && std::distance(rel.begin(), rel.end()) == 2 && *rel.begin() == "checkpoints" &&
                   rel.filename() != ".." && rel.filename() != ".",
               where.field("dir").str(), ": expected checkpoints/<tag>, got '", dir, "'");
  const fs::path folder = dir_ / rel;
  std::pair<fs::path, fs::path> files{folder / kModelFile, folder / kOptimizerFile};
  for (const auto& [key, f] : {std::pair{"model", files.first}, std::pair{"optimizer", files.second}}) {
    const io::JsonWhere at = where.field(key);
    const io::Json& recorded = io::asObject(io::requireField(set, key, where), at);
    WINNAV_CHECK(fs::exists(f), f.string(), ": missing, but ", lastFile, " names it (the checkpoint set is incomplete)");
    const io::Json actual = digest(f);
    const int64_t bytes = io::asInt(io::requireField(recorded, "bytes", at), at.field("bytes"));
    const std::string hash = io::asString(io::requireField(recorded, "fnv1a64", at), at.field("fnv1a64"));
    WINNAV_CHECK(actual["bytes"].get<int64_t>() == bytes && actual["fnv1a64"].get<std::string>() == hash, f.string(),
                 ": damaged: ", actual["bytes"].get<int64_t>(), " bytes with checksum ",
                 actual["fnv1a64"].get<std::string>(), ", but ", lastFile, " recorded ", bytes, " bytes with checksum ",
                 hash, " (resume from a copy of the run, or start it again)");
  }
  return files;
}

void RunFolder::rewindLog(const std::string& key, int64_t value) const {
  const fs::path f = file("log.jsonl");
  if (!fs::exists(f)) return;
  std::ifstream in(f);
  std::ostringstream kept;
  bool dropped = false;
  int64_t lineNo = 0;
  for (std::string line; std::getline(in, line);) {
    ++lineNo;
    if (line.empty()) continue;
    const io::Json j = io::parseJson(line, f.string() + ": line " + std::to_string(lineNo));
    if (j.is_object() && j.contains(key) && j[key].is_number_integer() && j[key].get<int64_t>() > value) {
      dropped = true;
      continue;
    }
    kept << line << '\n';
  }
  if (dropped) writeFileAtomically(f, kept.str());
}

void RunFolder::appendLine(const std::string& name, const io::Json& line) const {
  const std::filesystem::path f = file(name);
  std::error_code ec;
  const auto before = std::filesystem::exists(f, ec) ? std::filesystem::file_size(f, ec) : 0;
  std::ofstream log(f, std::ios::app);
  log << line.dump() << "\n";
  log.flush();
  if (!log.good()) {
    // No half line left behind for a resume to trip over.
    log.close();
    if (!ec) std::filesystem::resize_file(f, before, ec);
    fail(f.string(), ": cannot append (disk full?)");
  }
}

void loadInitialWeights(torch::nn::Module& net, const std::filesystem::path& file, const std::string& what,
                        const std::string& needs, const std::function<bool(const std::string&)>& mayBeMissing) {
  WINNAV_CHECK(std::filesystem::exists(file), file.string(), ": missing (--init: give a run's best.pt or last.pt)");
  const models::NamedTensors from = models::readModuleArchive(file);
  std::unordered_map<std::string, torch::Tensor> mine;
  for (auto& p : net.named_parameters()) mine.emplace(p.key(), p.value());
  for (auto& b : net.named_buffers()) mine.emplace(b.key(), b.value());
  torch::NoGradGuard noGrad;
  std::unordered_set<std::string> copied;
  for (const auto& [name, tensor] : from) {
    const auto it = mine.find(name);
    WINNAV_CHECK(it != mine.end(), file.string(), ": tensor '", name, "' has no place in this ", what,
                 " (--init needs ", needs, ")");
    WINNAV_CHECK(it->second.sizes() == tensor.sizes(), file.string(), ": tensor '", name, "' has shape ",
                 tensor.sizes(), ", this ", what, "'s has ", it->second.sizes(), " (--init needs ", needs, ")");
    it->second.copy_(tensor);
    copied.insert(name);
  }
  for (const auto& [name, tensor] : mine) {
    WINNAV_CHECK(copied.count(name) > 0 || (mayBeMissing && mayBeMissing(name)), file.string(),
                 ": has no tensor '", name, "' (--init needs ", needs, ")");
  }
}

}  // namespace winnav::train::detail
