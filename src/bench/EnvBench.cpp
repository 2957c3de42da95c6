#include <chrono>

#include "winnav/bench/Benchmarks.h"
#include "winnav/bench/NaiveEnv.h"
#include "winnav/core/Log.h"
#include "winnav/eval/TaskData.h"
#include "winnav/sim/BatchEnv.h"

namespace winnav::bench {
namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

EnvBenchResult runEnvBench(const std::filesystem::path& root, const std::string& split,
                           int32_t batchSize, int32_t repeats) {
  const eval::TaskData data = eval::TaskData::load(root, io::Task::kR2R, split);
  const sim::EpisodeSet& eps = data.episodes;
  EnvBenchResult result;
  result.episodes = static_cast<int64_t>(eps.size());
  result.batchSize = batchSize;
  constexpr int32_t kMaxActions = 64;

  // Batched environment with cached tables.
  sim::EnvConfig config;
  config.batchSize = batchSize;
  config.maxActions = kMaxActions;
  sim::BatchEnv env(data.graphs, *data.tables, config);
  std::vector<std::vector<sim::TrajectoryPoint>> batchedTraj(eps.size());
  std::vector<const sim::Episode*> batch;
  int64_t steps = 0;
  const auto t0 = Clock::now();
  for (int32_t r = 0; r < repeats; ++r) {
    for (size_t first = 0; first < eps.size(); first += static_cast<size_t>(batchSize)) {
      batch.clear();
      for (size_t i = first; i < std::min(eps.size(), first + batchSize); ++i)
        batch.push_back(&eps[i]);
      env.reset(batch);
      while (!env.allDone()) {
        steps += env.numActive();
        env.step(env.observation().teacherAction.data());
      }
      if (r == 0) {
        for (size_t i = 0; i < batch.size(); ++i)
          batchedTraj[first + i] = env.trajectory(static_cast<int32_t>(i));
      }
    }
  }
  const double batchedS = secondsSince(t0);
  result.steps = steps / repeats;
  result.batchedStepsPerS = static_cast<double>(steps) / batchedS;

  // Naive environment, one episode at a time.
  int64_t naiveSteps = 0;
  bool match = true;
  const auto t1 = Clock::now();
  for (int32_t r = 0; r < repeats; ++r) {
    for (size_t i = 0; i < eps.size(); ++i) {
      NaiveEnv naive(data.graphs.graph(eps[i].scanIndex), data.tables->camera());
      naive.reset(eps[i]);
      for (int32_t a = 0; a < kMaxActions && !naive.done(); ++a) {
        const auto cands = naive.candidates();
        naive.step(naive.teacher(cands), cands);
        ++naiveSteps;
      }
      if (r == 0) {
        const auto& t = naive.trajectory();
        const auto& b = batchedTraj[i];
        match = match && t.size() == b.size();
        for (size_t k = 0; match && k < t.size(); ++k) {
          match = t[k].node == b[k].node && t[k].headingRad == b[k].headingRad &&
                  t[k].elevationRad == b[k].elevationRad;
        }
      }
    }
  }
  const double naiveS = secondsSince(t1);
  result.naiveStepsPerS = static_cast<double>(naiveSteps) / naiveS;
  result.ratio = result.batchedStepsPerS / result.naiveStepsPerS;
  result.trajectoriesMatch = match && naiveSteps == steps;
  return result;
}

}  // namespace winnav::bench
