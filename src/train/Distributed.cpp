#include "winnav/train/Distributed.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "winnav/core/ChildProcess.h"
#include "winnav/core/Error.h"

namespace winnav::train {
namespace {

// The variable `name` as an integer in [lo, hi]; `fallback` where it is unset.
int64_t envInt(const char* name, int64_t fallback, int64_t lo, int64_t hi) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  const long long n = std::strtoll(v, &end, 10);
  WINNAV_CHECK(end != v && *end == '\0', "environment variable ", name, ": '", v, "' is not an integer");
  WINNAV_CHECK(n >= lo && n <= hi, "environment variable ", name, " must be in ", lo, "..", hi, ", got ", n);
  return n;
}

}  // namespace

RankSpec rankFromEnvironment() {
  RankSpec s;
  s.worldSize = static_cast<int32_t>(envInt("WORLD_SIZE", 1, 1, 1024));
  if (!s.distributed()) return s;
  s.rank = static_cast<int32_t>(envInt("RANK", -1, 0, s.worldSize - 1));
  WINNAV_CHECK(s.rank >= 0, "environment variable RANK is unset but WORLD_SIZE is ", s.worldSize);
  if (const char* addr = std::getenv("MASTER_ADDR"); addr != nullptr && *addr != '\0') s.masterAddr = addr;
  s.masterPort = static_cast<int32_t>(envInt("MASTER_PORT", s.masterPort, 1, 65535));
  return s;
}

int32_t freeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  WINNAV_CHECK(fd >= 0, "cannot open a socket to find a free port");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0;
  ::close(fd);
  WINNAV_CHECK(ok, "cannot find a free port on 127.0.0.1");
  return ntohs(addr.sin_port);
}

LocalRanks::LocalRanks(const std::filesystem::path& executable, const std::vector<std::string>& args, int32_t worldSize,
                       const std::filesystem::path& logDir)
    : logDir_(logDir) {
  WINNAV_CHECK(worldSize >= 1 && worldSize <= 64, "--nproc must be in 1..64, got ", worldSize);
  spec_.worldSize = worldSize;
  spec_.masterAddr = "127.0.0.1";
  spec_.masterPort = freeLoopbackPort();
  if (worldSize == 1) return;
  std::filesystem::create_directories(logDir);
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string v = *e;
    if (v.rfind("RANK=", 0) == 0 || v.rfind("WORLD_SIZE=", 0) == 0 || v.rfind("MASTER_ADDR=", 0) == 0 ||
        v.rfind("MASTER_PORT=", 0) == 0) {
      continue;
    }
    env.push_back(v);
  }
  env.push_back("WORLD_SIZE=" + std::to_string(worldSize));
  env.push_back("MASTER_ADDR=" + spec_.masterAddr);
  env.push_back("MASTER_PORT=" + std::to_string(spec_.masterPort));
  for (int32_t r = 1; r < worldSize; ++r) {
    std::vector<std::string> renv = env;
    renv.push_back("RANK=" + std::to_string(r));
    const pid_t pid =
        spawnLogged(executable, args, logDir / ("rank" + std::to_string(r) + ".log"), /*append=*/false, renv);
    WINNAV_CHECK(pid > 0, "--nproc: cannot start rank ", r, " (", executable.string(), ")");
    children_.push_back(pid);
  }
}

LocalRanks::~LocalRanks() {
  for (pid_t pid : children_) ::kill(pid, SIGTERM);
  for (pid_t pid : children_) {
    int status = 0;
    ::waitpid(pid, &status, 0);
  }
}

void LocalRanks::wait() {
  std::string failure;
  for (size_t k = 0; k < children_.size(); ++k) {
    int status = 0;
    ::waitpid(children_[k], &status, 0);
    if (failure.empty() && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      const std::filesystem::path log = logDir_ / ("rank" + std::to_string(k + 1) + ".log");
      failure = "rank " + std::to_string(k + 1) + " failed: " + lastLine(log) + " (log: " + log.string() + ")";
    }
  }
  children_.clear();
  WINNAV_CHECK(failure.empty(), "train: ", failure);
}

}  // namespace winnav::train
