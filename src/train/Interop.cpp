#include "winnav/train/Interop.h"

#include <map>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/BoundedRead.h"
#include "winnav/core/Error.h"
#include "winnav/io/JsonReader.h"
#include "winnav/models/StateDict.h"
#include "winnav/models/TextEncoder.h"

namespace winnav::train {
namespace fs = std::filesystem;

namespace {

bool inside(const fs::path& file, const fs::path& dir) {
  std::error_code ec;
  const fs::path f = fs::weakly_canonical(file, ec), d = fs::weakly_canonical(dir, ec);
  const auto rel = f.lexically_relative(d);
  return !rel.empty() && *rel.begin() != "..";
}

std::string readConfig(const fs::path& runDir) {
  const fs::path config = runDir / "config.json";
  std::error_code ec;
  WINNAV_CHECK(fs::is_regular_file(config, ec), config.string(), ": missing (is ", runDir.string(),
               " a run folder of winnav train?)");
  return readTextBounded(config);
}

}  // namespace

ExportReport exportAgentStateDict(const fs::path& runDir, const std::string& checkpoint, const fs::path& out) {
  WINNAV_CHECK(!inside(out, runDir), "--out ", out.string(), ": lies inside the run folder ", runDir.string(),
               "; write the export elsewhere");
  const std::string config = readConfig(runDir);
  const fs::path model = runDir / checkpoint;
  models::NamedTensors tensors = models::readModuleArchive(model);
  ExportReport report;
  for (auto& [name, t] : tensors) {
    const std::string exported = models::exportedAgentName(name);
    if (exported != name) ++report.textEncoderTensors;
    name = exported;
    report.parameters += t.numel();
  }
  report.tensors = static_cast<int64_t>(tensors.size());
  models::writeStateDict(tensors, out);
  report.sidecar = out.string() + ".json";
  const io::Json sidecar = {{"source", fs::absolute(model).string()},
                            {"tensors", report.tensors},
                            {"text_encoder", "bert.* (Hugging Face BertModel names; strip 'bert.' for BertModel)"},
                            {"config", io::parseJson(config, (runDir / "config.json").string())}};
  writeFileAtomically(report.sidecar, sidecar.dump(2) + "\n");
  return report;
}

ImportReport importAgentStateDict(const fs::path& stateDict, const fs::path& runDir, const fs::path& outDir) {
  std::error_code ec;
  WINNAV_CHECK(!fs::exists(outDir, ec) || fs::is_empty(outDir, ec), "--out ", outDir.string(),
               ": exists and is not empty; import writes a new run folder");
  const std::string config = readConfig(runDir);
  const models::NamedTensors agent = models::readModuleArchive(runDir / "best.pt");
  // By the names export writes, and a BERT checkpoint's under the names BertModel reads.
  std::map<std::string, torch::Tensor> byName, byBertName;
  std::map<std::string, std::string> original;  // normalised -> as in the file
  for (const auto& [name, t] : models::readStateDict(stateDict)) {
    byName[name] = t;
    const std::string bert = models::bertModelName(name);
    if (bert != name || name.rfind("bert.", 0) == 0) {
      byBertName[bert] = t;
      original[bert] = name;
    }
  }
  ImportReport report;
  std::map<std::string, bool> used;
  models::NamedTensors loaded;
  for (const auto& [name, current] : agent) {
    const std::string exported = models::exportedAgentName(name);
    torch::Tensor t;
    std::string from = exported;
    if (auto it = byName.find(exported); it != byName.end()) {
      t = it->second;
    } else if (exported != name) {
      const std::string bert = models::bertModelName(exported);
      if (auto b = byBertName.find(bert); b != byBertName.end()) {
        t = b->second;
        from = original[bert];
      }
    }
    WINNAV_CHECK(t.defined(), stateDict.string(), ": has no tensor '", exported, "' (the agent of ",
                 runDir.string(), " needs it)");
    WINNAV_CHECK(t.sizes() == current.sizes(), stateDict.string(), ": '", from, "' has shape ", t.sizes(), ", the agent of ",
                 runDir.string(), " has ", current.sizes());
    WINNAV_CHECK(t.is_floating_point() == current.is_floating_point(), stateDict.string(), ": '", from,
                 "' has dtype ", t.dtype(), ", the agent's is ", current.dtype());
    used[from] = true;
    loaded.emplace_back(name, t.to(current.scalar_type()).contiguous());
  }
  for (const auto& [name, t] : byName) {
    if (!used.count(name)) report.ignored.push_back(name);
  }
  report.tensors = static_cast<int64_t>(loaded.size());
  fs::create_directories(outDir, ec);
  WINNAV_CHECK(!ec, outDir.string(), ": cannot create the run folder: ", ec.message());
  writeFileAtomically(outDir / "config.json", config);
  models::writeModuleArchiveLike(runDir / "best.pt", loaded, outDir / "best.pt");
  const io::Json note = {{"imported_from", fs::absolute(stateDict).string()},
                         {"architecture_of", fs::absolute(runDir).string()},
                         {"tensors", report.tensors},
                         {"ignored", report.ignored}};
  writeFileAtomically(outDir / "import.json", note.dump(2) + "\n");
  return report;
}

AverageReport averageAgents(const std::vector<fs::path>& runs, const fs::path& outDir) {
  WINNAV_CHECK(runs.size() >= 2, "average: give two or more --run folders (got ", runs.size(), ")");
  std::error_code ec;
  WINNAV_CHECK(!fs::exists(outDir, ec) || fs::is_empty(outDir, ec), "--out ", outDir.string(),
               ": exists and is not empty; average writes a new run folder");
  const std::string config = readConfig(runs[0]);
  const auto agentOf = [](const std::string& text, const fs::path& run) {
    const io::Json c = io::parseJson(text, (run / "config.json").string());
    const io::JsonWhere where((run / "config.json").string());
    const io::Json& t = io::requireField(c, "train", where);
    return io::asString(io::requireField(t, "agent", where.field("train")), where.field("train").field("agent"));
  };
  const std::string agent = agentOf(config, runs[0]);
  models::NamedTensors mean = models::readModuleArchive(runs[0] / "best.pt");
  for (auto& entry : mean) entry.second = entry.second.clone();
  AverageReport report;
  for (size_t k = 1; k < runs.size(); ++k) {
    const fs::path& run = runs[k];
    const std::string other = agentOf(readConfig(run), run);
    WINNAV_CHECK(other == agent, run.string(), "/config.json: field 'train.agent' is '", other, "', but ",
                 runs[0].string(), " is a ", agent, " run");
    std::map<std::string, torch::Tensor> byName;
    for (const auto& [name, t] : models::readModuleArchive(run / "best.pt")) byName[name] = t;
    WINNAV_CHECK(byName.size() == mean.size(), (run / "best.pt").string(), ": has ", byName.size(), " tensors, ",
                 (runs[0] / "best.pt").string(), " has ", mean.size());
    for (auto& [name, sum] : mean) {
      const auto it = byName.find(name);
      WINNAV_CHECK(it != byName.end(), (run / "best.pt").string(), ": has no tensor '", name, "'");
      WINNAV_CHECK(it->second.sizes() == sum.sizes(), (run / "best.pt").string(), ": '", name, "' has shape ",
                   it->second.sizes(), ", ", (runs[0] / "best.pt").string(), " has ", sum.sizes());
      if (sum.is_floating_point()) {
        sum.add_(it->second.to(sum.scalar_type()));
      } else {
        WINNAV_CHECK(torch::equal(sum, it->second), (run / "best.pt").string(), ": integer tensor '", name,
                     "' differs from ", (runs[0] / "best.pt").string(), "'s (only floating-point tensors are averaged)");
      }
    }
  }
  for (auto& [name, sum] : mean) {
    if (sum.is_floating_point()) {
      sum.div_(static_cast<double>(runs.size()));
      ++report.tensors;
    } else {
      ++report.constant;
    }
  }
  fs::create_directories(outDir, ec);
  WINNAV_CHECK(!ec, outDir.string(), ": cannot create the run folder: ", ec.message());
  writeFileAtomically(outDir / "config.json", config);
  models::writeModuleArchiveLike(runs[0] / "best.pt", mean, outDir / "best.pt");
  io::Json from = io::Json::array();
  for (const fs::path& run : runs) from.push_back(fs::absolute(run).string());
  writeFileAtomically(outDir / "average.json",
                      io::Json{{"averaged_from", from}, {"tensors", report.tensors}}.dump(2) + "\n");
  return report;
}

}  // namespace winnav::train
