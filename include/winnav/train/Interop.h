#pragma once
/// A trained agent to and from PyTorch: `winnav export` writes a run's model as a torch.save
/// state dict (models::exportedAgentName: Hugging Face names for the text encoder) and
/// `winnav import` reads one (such a file, changed or fine-tuned in Python) back into a run
/// folder that every winnav command takes.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace winnav::train {

struct ExportReport {
  int64_t tensors = 0;
  int64_t textEncoderTensors = 0;  ///< under bert.*
  int64_t parameters = 0;          ///< numbers in all
  std::filesystem::path sidecar;   ///< `out`.json: the run's config and where it came from
};

/// `runDir`/`checkpoint` (best.pt) as a state dict at `out`, and `out`.json beside it. Throws
/// Error naming the file for a run without the checkpoint or config.json, or `out` inside the
/// run folder.
ExportReport exportAgentStateDict(const std::filesystem::path& runDir, const std::string& checkpoint,
                                  const std::filesystem::path& out);

struct ImportReport {
  int64_t tensors = 0;               ///< read into the agent
  std::vector<std::string> ignored;  ///< names of the file the agent has no parameter for
};

/// A new run folder `outDir` whose best.pt holds the tensors of `stateDict` and whose
/// config.json is `runDir`'s (the architecture the tensors must fit). Names are looked up as
/// exportAgentStateDict writes them; a Hugging Face BERT's names (bert., LayerNorm gamma/beta)
/// are read for the text encoder too. Throws Error naming the file and the tensor for a missing
/// or misshapen one, and refuses an `outDir` that exists and is not empty (nothing is lost).
ImportReport importAgentStateDict(const std::filesystem::path& stateDict, const std::filesystem::path& runDir,
                                  const std::filesystem::path& outDir);

struct AverageReport {
  int64_t tensors = 0;   ///< averaged (floating point)
  int64_t constant = 0;  ///< integer tensors, equal in every run and copied
};

/// A new run folder `outDir` whose best.pt is the element-wise mean of the best.pt of `runs`
/// (a "model soup": runs fine-tuned from one start, e.g. seeds of one stage) and whose
/// config.json is the first run's; average.json names the runs. Throws Error naming the run
/// and the tensor for fewer than two runs, runs of another agent, a tensor missing or of
/// another shape, or integer tensors that differ; refuses an `outDir` that exists and is not
/// empty (nothing is lost).
AverageReport averageAgents(const std::vector<std::filesystem::path>& runs, const std::filesystem::path& outDir);

}  // namespace winnav::train
