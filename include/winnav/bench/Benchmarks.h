#pragma once
/// Benchmarks behind `winnav bench env` and `winnav bench eval`. Each measures winnav against a
/// reference implementation in the same run and reports the ratio; they also cross-check that
/// both give the same answer.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace winnav::bench {

struct EnvBenchResult {
  int64_t episodes = 0;
  int64_t steps = 0;            ///< decisions taken (stops included) per pass
  double batchedStepsPerS = 0;  ///< sim::BatchEnv, all episodes in batches
  double naiveStepsPerS = 0;    ///< NaiveEnv, one agent at a time
  double ratio = 0;             ///< batched / naive
  int32_t batchSize = 0;
  bool trajectoriesMatch = false;
};

/// Follows the teacher on every episode of `split` with both environments.
EnvBenchResult runEnvBench(const std::filesystem::path& root, const std::string& split,
                           int32_t batchSize, int32_t repeats);

/// One command run as a whole process, several times: what a user waits for and the memory it
/// takes, start-up (loading shared libraries) included.
struct ProcessTiming {
  std::string command;  ///< the program and its first word, e.g. "winnav eval"
  double medianMs = 0;  ///< median wall time over the runs
  double peakRssMb = 0;  ///< largest peak resident memory of a run
  int32_t runs = 0;
};

struct EvalBenchResult {
  int64_t trajectories = 0;
  double cppScoreMs = 0;     ///< scoring only (graphs and episodes loaded)
  double cppTotalMs = 0;     ///< loading graphs + episodes + predictions, then scoring
  double pythonScoreMs = 0;  ///< networkx reference, scoring only
  double pythonTotalMs = 0;  ///< networkx reference, load + all-pairs Dijkstra + scoring
  double scoreRatio = 0;
  double totalRatio = 0;
  double maxMetricDiff = 0;      ///< largest |C++ − Python| over the summary metrics
  std::string python;            ///< interpreter used
  double allScansLoadMs = 0;     ///< all 90 scans with distance tables
  double allScansPeakRssMb = 0;  ///< process peak resident memory after that load
  double allScansTableMb = 0;    ///< bytes held by the GraphSet
  int64_t allScansNodes = 0;
  /// The same scoring as whole processes: `winnav eval` (no LibTorch), the same command in
  /// winnav-torch (every command, LibTorch loaded: what `winnav eval` was before the split), and
  /// the Python reference. Empty when the programs are not beside this one.
  std::vector<ProcessTiming> processes;
};

/// Scores random-agent trajectories of `split` (R2R) with winnav and with
/// bench/eval_networkx.py (Debian python3-networkx). Throws Error when Python or networkx is
/// missing, with the package to install.
EvalBenchResult runEvalBench(const std::filesystem::path& root, const std::string& split,
                             int32_t repeats);

/// Runs `argv` (argv[0] a path) `runs` times with its output discarded; throws Error naming the
/// command when it cannot start or exits non-zero.
ProcessTiming timeProcess(const std::vector<std::string>& argv, const std::string& label, int32_t runs);

/// Peak resident set size of this process so far, MiB.
double peakRssMb();

}  // namespace winnav::bench
