#pragma once
/// Child processes whose output goes to a log file: the demo's training jobs and the ranks of
/// `--nproc` are both started this way.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace winnav {

/// Starts `executable args...` with stdout and stderr in `logFile` (appended, or truncated
/// first) and the environment `env` (empty: this process's). Returns the child's pid, or −1
/// when it cannot be started (the caller names what failed).
pid_t spawnLogged(const std::filesystem::path& executable, const std::vector<std::string>& args,
                  const std::filesystem::path& logFile, bool append, const std::vector<std::string>& env = {});

/// The last non-empty line of a text file; "" when there is none or the file cannot be read.
std::string lastLine(const std::filesystem::path& file);

}  // namespace winnav
