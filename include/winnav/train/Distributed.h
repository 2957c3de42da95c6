#pragma once
/// Data-parallel training over c10d (LibTorch's distributed engine; ProcessGroupGloo on CPU):
/// which rank this process is. The conventions are torchrun's: RANK, WORLD_SIZE, MASTER_ADDR and
/// MASTER_PORT in the environment; rank 0 hosts the rendezvous store at MASTER_ADDR:MASTER_PORT.
/// No LibTorch in this header.
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace winnav::train {

struct RankSpec {
  int32_t rank = 0;
  int32_t worldSize = 1;  ///< 1: a single process, no process group
  std::string masterAddr = "127.0.0.1";
  int32_t masterPort = 29500;
  bool distributed() const { return worldSize > 1; }
};

/// RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT from the environment; a single process where
/// WORLD_SIZE is unset. Throws Error naming the variable for a value that is not a number or out
/// of range (rank outside 0..WORLD_SIZE−1, port outside 1..65535).
RankSpec rankFromEnvironment();

/// A TCP port on 127.0.0.1 that was free a moment ago, for ranks launched on this machine.
int32_t freeLoopbackPort();

/// Ranks 1..worldSize−1 of a run on this machine, as children: `executable args...` with
/// RANK, WORLD_SIZE, MASTER_ADDR=127.0.0.1 and MASTER_PORT set, stdout and stderr appended
/// to logDir/rank<k>.log. The caller is rank 0 (spec()). Destroyed before wait(), it ends the
/// children (SIGTERM) and reaps them, so that a failing rank 0 leaves none behind.
class LocalRanks {
 public:
  LocalRanks(const std::filesystem::path& executable, const std::vector<std::string>& args, int32_t worldSize,
             const std::filesystem::path& logDir);
  ~LocalRanks();
  LocalRanks(const LocalRanks&) = delete;
  LocalRanks& operator=(const LocalRanks&) = delete;
  /// Rank 0's place in the group.
  const RankSpec& spec() const { return spec_; }
  /// Waits for every child; throws Error naming the first that failed, its log's last line and
  /// the log file.
  void wait();

 private:
  RankSpec spec_;
  std::filesystem::path logDir_;
  std::vector<pid_t> children_;
};

}  // namespace winnav::train
