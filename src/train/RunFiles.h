#pragma once
// Internal to winnav_train: what every trainer's run folder needs — files written atomically
// (a temporary file, then a rename, so a kill never leaves a half-written checkpoint under the
// real name) and wall-clock seconds for logs.
#include <torch/torch.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "winnav/core/Error.h"

namespace winnav::train::detail {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

inline void atomicWriteText(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    WINNAV_CHECK(out.good(), tmp.string(), ": cannot write");
  }
  std::filesystem::rename(tmp, file);
}

/// A module or optimizer, via torch::save.
template <typename T>
void atomicTorchSave(const T& object, const std::filesystem::path& file) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  torch::save(object, tmp.string());
  std::filesystem::rename(tmp, file);
}

}  // namespace winnav::train::detail
