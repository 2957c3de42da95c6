#pragma once
/// State dicts as PyTorch writes and reads them (`torch.save(model.state_dict(), f)`,
/// `torch.load(f)`, Hugging Face's `pytorch_model.bin`), and winnav's own checkpoints (the
/// nested TorchScript archives `torch::save(module)` writes) as flat lists of named tensors.
#include <torch/torch.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace winnav::models {

using NamedTensors = std::vector<std::pair<std::string, torch::Tensor>>;

/// True when `file` is a torch.save archive (a zip holding data.pkl and no TorchScript code),
/// false for anything else (a TorchScript archive such as a winnav checkpoint included).
bool isTorchSaveFile(const std::filesystem::path& file);

/// The tensors of a torch.save file, in file order. Reads the zip format (torch >= 1.6, the
/// default since 2020) with a pickle reader that knows only what a state dict holds: dicts
/// (OrderedDict included, its _metadata ignored), tensors and parameters of any dtype and
/// layout, strings and numbers. Nested dicts give dotted names ({"model": {"w": t}} -> "model.w");
/// values that are not tensors are skipped. Nothing of the file is executed: any other Python
/// object is refused by name, as torch.load(weights_only=True) does. Throws Error naming the
/// file for a missing file, the legacy format (re-save with a current torch), a damaged archive
/// or a file without tensors.
NamedTensors readStateDict(const std::filesystem::path& file);

/// Writes `tensors` as a dict in torch.save's format (Python's torch.load returns a dict of
/// the same names and values), atomically. Throws Error naming the file on a failed write or a
/// repeated name.
void writeStateDict(const NamedTensors& tensors, const std::filesystem::path& file);

/// The parameters and buffers of a checkpoint written by torch::save(module) (best.pt, last.pt),
/// with the module's dotted names ("text.layer0.query.weight"), in archive order. Throws Error
/// naming the file when it cannot be read.
NamedTensors readModuleArchive(const std::filesystem::path& file);

/// The checkpoint `like` (a torch::save(module) archive) with every tensor replaced by the one
/// of the same dotted name in `tensors`, written atomically to `file`: torch::load reads it into
/// the module `like` was saved from (its archive keeps even the submodules without parameters,
/// which torch::load requires). Throws Error naming the tensor `tensors` lacks.
void writeModuleArchiveLike(const std::filesystem::path& like, const NamedTensors& tensors,
                            const std::filesystem::path& file);

/// A navigation agent's parameter name in an exported state dict: the text encoder's
/// ("text.layer0.query.weight") under Hugging Face names with the "bert." prefix of BertFor*
/// checkpoints ("bert.encoder.layer.0.attention.self.query.weight"), so that
/// {k[5:]: v for k, v in sd.items() if k.startswith("bert.")} loads into a BertModel; every
/// other name as winnav has it.
std::string exportedAgentName(const std::string& ours);

}  // namespace winnav::models
