#pragma once
/// A pool of `winnav train` child processes: how the demo trains its agents side by side, each
/// run in a process of its own (one thread, its own RNG streams), so that a run gives the same
/// bytes alone or beside others.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace winnav::experiments {

/// Receives one progress line (no trailing newline); the CLI prints it to stderr.
using ProgressFn = std::function<void(const std::string&)>;

/// One child process: `executable args...`, its output appended to `run`/train.log.
struct TrainJob {
  std::string label;              ///< names the job in progress lines and errors
  std::filesystem::path run;      ///< run folder, created before the start
  std::vector<std::string> args;  ///< after the executable, e.g. {"train", "--data", ...}
};

/// Runs `jobs` in order, `parallel` at a time, as children of `executable` (the winnav binary),
/// stdout and stderr of each in RUN/train.log. Reports every start and end, and each 30 s the
/// latest line of every running job's log. After the first failure no further job starts; when
/// the running ones have ended, throws Error naming the failed job, its log's last line and the
/// log file. Throws Error when a child cannot be started.
void runTrainJobs(const std::vector<TrainJob>& jobs, int32_t parallel, const std::filesystem::path& executable,
                  const ProgressFn& progress);

}  // namespace winnav::experiments
