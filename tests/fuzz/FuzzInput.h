#pragma once
// Shared by the libFuzzer harnesses: every loader takes a path, so each input is written to a
// file of this process (named as the loader expects) and loaded; a winnav::Error is the
// expected answer to bad input, anything else (a crash, a sanitizer report, another
// exception, a hang) is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "winnav/core/Error.h"

namespace winnav::fuzz {

/// `data` written to <tmp>/winnav_fuzz_<pid>/<name>; returns the path.
inline std::filesystem::path writeInput(const uint8_t* data, size_t size, const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("winnav_fuzz_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / name;
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  return file;
}

/// Runs `load`, accepting winnav::Error as the answer to bad input.
template <typename Fn>
void expectCleanError(Fn&& load) {
  try {
    load();
  } catch (const winnav::Error&) {
  }
}

}  // namespace winnav::fuzz
