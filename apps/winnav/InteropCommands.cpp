// `winnav export` and `winnav import`: a trained agent to and from a PyTorch state dict
// (train/Interop.h).
#include <CLI/CLI.hpp>
#include <cstdio>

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
}

}  // namespace winnav::cli
