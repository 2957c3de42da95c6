#include "winnav/experiments/TrainJobs.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "winnav/core/ChildProcess.h"
#include "winnav/core/Error.h"
#include "winnav/core/Timer.h"

namespace winnav::experiments {
namespace fs = std::filesystem;

void runTrainJobs(const std::vector<TrainJob>& jobs, int32_t parallel, const fs::path& executable,
                  const ProgressFn& progress) {
  const std::string self = executable.string();
  auto report = [&](const std::string& line) {
    if (progress) progress(line);
  };
  struct Running {
    pid_t pid;
    size_t job;
  };
  std::vector<Running> running;
  size_t next = 0;
  Timer sinceReport;
  std::string failure;
  while ((next < jobs.size() && failure.empty()) || !running.empty()) {
    while (failure.empty() && next < jobs.size() && static_cast<int32_t>(running.size()) < parallel) {
      const TrainJob& j = jobs[next];
      fs::create_directories(j.run);
      const std::string logFile = (j.run / "train.log").string();
      const pid_t pid = spawnLogged(executable, j.args, logFile, /*append=*/true);
      WINNAV_CHECK(pid > 0, "demo: cannot start ", self, " for ", j.label);
      report("  started " + j.label + " (log: " + logFile + ")");
      running.push_back({pid, next++});
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    for (size_t k = 0; k < running.size();) {
      int status = 0;
      if (waitpid(running[k].pid, &status, WNOHANG) == running[k].pid) {
        const TrainJob& j = jobs[running[k].job];
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        report(std::string("  ") + (ok ? "finished" : "FAILED") + " " + j.label);
        if (!ok && failure.empty()) {
          failure = j.label + " failed: " + lastLine(j.run / "train.log") + " (log: " + (j.run / "train.log").string() + ")";
        }
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
      } else {
        ++k;
      }
    }
    if (sinceReport.seconds() > 30) {
      sinceReport.restart();
      for (const Running& r : running) {
        std::string label = jobs[r.job].label;
        label.resize(std::max<size_t>(label.size(), 22), ' ');  // printf's %-22s
        report("  " + label + " " + lastLine(jobs[r.job].run / "train.log"));
      }
    }
  }
  WINNAV_CHECK(failure.empty(), "demo: ", failure);
}

}  // namespace winnav::experiments
