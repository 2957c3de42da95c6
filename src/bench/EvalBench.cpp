#include <fcntl.h>
#include <sys/ptrace.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <vector>

#include "winnav/agents/RuleAgents.h"
#include "winnav/bench/Benchmarks.h"
#include "winnav/core/Error.h"
#include "winnav/core/Paths.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/JsonReader.h"

namespace winnav::bench {
namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string runCommand(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  WINNAV_CHECK(pipe != nullptr, "cannot run: ", command);
  std::string output;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe.get())) > 0)
    output.append(buffer.data(), n);
  const int status = pclose(pipe.release());
  WINNAV_CHECK(status == 0, "command failed (status ", status, "): ", command,
               " — is Debian's python3-networkx installed? (scripts/setup.sh installs it)");
  return output;
}

std::string findPython() {
  // Debian's interpreter is the one python3-networkx installs into.
  for (const char* candidate : {"/usr/bin/python3", "python3"}) {
    const std::string probe = std::string(candidate) + " -c 'import networkx' >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) return candidate;
  }
  fail("no python3 with networkx found: install Debian's python3-networkx (scripts/setup.sh)");
}

}  // namespace

namespace {

/// VmHWM of a live process, MiB (0 when it cannot be read).
double highWaterMb(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // "VmHWM:  1234 kB"
  }
  return 0;
}

/// Runs argv once with its output discarded: wall ms and its own peak memory. The peak is read
/// from /proc while the child is held at its exit (ptrace): the kernel's rusage peak of a child
/// counts the memory of the process it was forked from, this one, with all scans loaded.
std::pair<double, double> runOnce(const std::vector<std::string>& argv, const std::string& label) {
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  const auto t0 = Clock::now();
  const pid_t pid = fork();
  WINNAV_CHECK(pid >= 0, "bench: cannot start ", label);
  if (pid == 0) {
    const int devNull = open("/dev/null", O_WRONLY);
    dup2(devNull, 1);
    dup2(devNull, 2);
    ptrace(PTRACE_TRACEME, 0, nullptr, nullptr);
    execv(cargv[0], cargv.data());
    _exit(127);
  }
  int status = 0;
  double peakMb = 0;
  waitpid(pid, &status, 0);  // stopped at exec (or already gone when exec failed)
  if (WIFSTOPPED(status)) {
    ptrace(PTRACE_SETOPTIONS, pid, nullptr, PTRACE_O_TRACEEXIT);
    ptrace(PTRACE_CONT, pid, nullptr, nullptr);
    while (waitpid(pid, &status, 0) == pid && WIFSTOPPED(status)) {
      const bool exiting = status >> 8 == (SIGTRAP | (PTRACE_EVENT_EXIT << 8));
      if (exiting) peakMb = highWaterMb(pid);
      // Signals other than ptrace's own stop are passed on.
      const int deliver = exiting || WSTOPSIG(status) == SIGTRAP ? 0 : WSTOPSIG(status);
      ptrace(PTRACE_CONT, pid, nullptr, reinterpret_cast<void*>(static_cast<intptr_t>(deliver)));
    }
  }
  const double ms = msSince(t0);
  WINNAV_CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0, "bench: ", label, " failed (status ", status, ")");
  return {ms, peakMb};
}

}  // namespace

ProcessTiming timeProcess(const std::vector<std::string>& argv, const std::string& label, int32_t runs) {
  ProcessTiming t;
  t.command = label;
  t.runs = runs;
  std::vector<double> ms;
  for (int32_t r = 0; r < runs; ++r) {
    const auto [wallMs, peakMb] = runOnce(argv, label);
    ms.push_back(wallMs);
    t.peakRssMb = std::max(t.peakRssMb, peakMb);
  }
  std::sort(ms.begin(), ms.end());
  t.medianMs = ms[ms.size() / 2];
  return t;
}

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is KiB on Linux
}

EvalBenchResult runEvalBench(const std::filesystem::path& root, const std::string& split,
                             int32_t repeats) {
  EvalBenchResult result;
  {
    // Memory first, while the process holds little else.
    const auto t0 = Clock::now();
    const auto all = graph::GraphSet::load(io::DatasetPaths::open(root));
    result.allScansLoadMs = msSince(t0);
    result.allScansPeakRssMb = peakRssMb();
    result.allScansTableMb = static_cast<double>(all.memoryBytes()) / (1024.0 * 1024.0);
    result.allScansNodes = all.numNodes();
  }
  const std::filesystem::path preds =
      std::filesystem::temp_directory_path() / ("winnav_bench_eval_" + split + ".json");
  {
    const eval::TaskData data = eval::TaskData::load(root, io::Task::kR2R, split);
    const auto predictions = agents::runRuleAgent(agents::RuleAgent::kRandom, data, 7);
    eval::writeSubmission(preds, predictions, data.episodes, data.graphs);
  }
  // winnav end to end: load everything, then score.
  const auto t0 = Clock::now();
  const eval::TaskData data = eval::TaskData::load(root, io::Task::kR2R, split, eval::TaskData::Use::kScore);
  const auto predictions = eval::readSubmission(preds);
  eval::EvalReport report =
      eval::evaluate(data.episodes, data.graphs, predictions, nullptr, preds.string());
  result.cppTotalMs = msSince(t0);
  const auto t1 = Clock::now();
  for (int32_t r = 0; r < repeats; ++r) {
    report = eval::evaluate(data.episodes, data.graphs, predictions, nullptr, preds.string());
  }
  result.cppScoreMs = msSince(t1) / repeats;
  result.trajectories = static_cast<int64_t>(predictions.size());

  result.python = findPython();
  const std::filesystem::path script = sourceDir() / "bench" / "eval_networkx.py";
  const std::string output = runCommand(
      result.python + " " + shellQuote(script.string()) + " --data " + shellQuote(root.string()) +
      " --split " + shellQuote(split) + " --preds " + shellQuote(preds.string()));
  const io::Json py = io::parseJson(output, "bench/eval_networkx.py output");
  result.pythonScoreMs = py.at("score_ms").get<double>();
  result.pythonTotalMs = py.at("total_ms").get<double>();
  for (const auto& [key, value] : report.summary()) {
    result.maxMetricDiff =
        std::max(result.maxMetricDiff, std::abs(value - py.at("metrics").at(key).get<double>()));
  }
  // Whole processes, the programs beside this one.
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::read_symlink("/proc/self/exe", ec).parent_path();
  const std::vector<std::string> evalArgs{"eval", "--data", root.string(), "--split", split,
                                          "--preds", preds.string(), "--json"};
  constexpr int32_t kRuns = 5;
  for (const char* program : {"winnav", "winnav-torch"}) {
    if (ec || !std::filesystem::is_regular_file(dir / program)) continue;
    std::vector<std::string> argv{(dir / program).string()};
    argv.insert(argv.end(), evalArgs.begin(), evalArgs.end());
    result.processes.push_back(timeProcess(argv, std::string(program) + " eval", kRuns));
  }
  std::vector<std::string> python{result.python, script.string(), "--data", root.string(), "--split", split,
                                  "--preds", preds.string()};
  if (result.python.find('/') == std::string::npos) python.insert(python.begin(), "/usr/bin/env");
  result.processes.push_back(timeProcess(python, "python3 bench/eval_networkx.py", kRuns));
  result.scoreRatio = result.pythonScoreMs / result.cppScoreMs;
  result.totalRatio = result.pythonTotalMs / result.cppTotalMs;
  std::filesystem::remove(preds, ec);
  return result;
}

}  // namespace winnav::bench
