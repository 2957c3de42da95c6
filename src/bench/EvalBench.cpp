#include <sys/resource.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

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
  const eval::TaskData data = eval::TaskData::load(root, io::Task::kR2R, split);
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
  result.scoreRatio = result.pythonScoreMs / result.cppScoreMs;
  result.totalRatio = result.pythonTotalMs / result.cppTotalMs;
  std::error_code ec;
  std::filesystem::remove(preds, ec);
  return result;
}

}  // namespace winnav::bench
