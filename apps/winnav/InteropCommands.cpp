// `winnav export` and `winnav import`: a trained agent to and from a PyTorch state dict
// (train/Interop.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <vector>

#include "Commands.h"
#include "winnav/train/Interop.h"

namespace winnav::cli {
namespace {

struct ExportOptions {
  std::filesystem::path run, out;
  std::string checkpoint = "best.pt";
};

struct ImportOptions {
  std::filesystem::path stateDict, run, out;
};

struct AverageOptions {
  std::vector<std::filesystem::path> runs;
  std::filesystem::path out;
};

}  // namespace

void registerInteropCommands(CLI::App& app) {
  auto e = std::make_shared<ExportOptions>();
  auto* exportCmd = app.add_subcommand(
      "export", "Write a trained agent as a PyTorch state dict (torch.load reads it; BERT under Hugging Face names)");
  exportCmd->add_option("--run", e->run, "agent run folder (winnav train --out)")->required();
  exportCmd->add_option("--out", e->out, "state dict to write, e.g. model.pt (and model.pt.json: the run's config)")
      ->required();
  exportCmd->add_option("--checkpoint", e->checkpoint, "which model of the run: best.pt or last.pt");
  exportCmd->callback([e] {
    const auto r = train::exportAgentStateDict(e->run, e->checkpoint, e->out);
    std::printf("exported %lld tensors (%lld numbers; %lld of the text encoder, as bert.* Hugging Face names) to %s; "
                "the run's config in %s\n",
                static_cast<long long>(r.tensors), static_cast<long long>(r.parameters),
                static_cast<long long>(r.textEncoderTensors), e->out.c_str(), r.sidecar.c_str());
  });

  auto i = std::make_shared<ImportOptions>();
  auto* importCmd = app.add_subcommand(
      "import", "Read a PyTorch state dict (winnav export's, changed in Python) into a new agent run folder");
  importCmd->add_option("--state-dict", i->stateDict, "torch.save file of the agent's tensors")->required();
  importCmd->add_option("--run", i->run, "run folder whose config.json gives the architecture")->required();
  importCmd->add_option("--out", i->out, "new run folder (config.json, best.pt, import.json)")->required();
  importCmd->callback([i] {
    const auto r = train::importAgentStateDict(i->stateDict, i->run, i->out);
    std::printf("imported %lld tensors into %s/best.pt", static_cast<long long>(r.tensors), i->out.c_str());
    if (!r.ignored.empty()) {
      std::printf("; ignored %zu the agent has no parameter for (first: %s)", r.ignored.size(), r.ignored[0].c_str());
    }
    std::printf("\n");
  });

  auto a = std::make_shared<AverageOptions>();
  auto* averageCmd = app.add_subcommand(
      "average", "Average the best.pt of agent runs of one start (seeds of a stage) into a new run folder");
  averageCmd->add_option("--run", a->runs, "agent run folder, once per run (two or more)")->required();
  averageCmd->add_option("--out", a->out, "new run folder (config.json of the first run, best.pt, average.json)")
      ->required();
  averageCmd->callback([a] {
    const auto r = train::averageAgents(a->runs, a->out);
    std::printf("averaged %lld tensors of %zu runs into %s/best.pt (%lld integer tensors, equal in all, copied)\n",
                static_cast<long long>(r.tensors), a->runs.size(), a->out.c_str(), static_cast<long long>(r.constant));
  });
}

}  // namespace winnav::cli
