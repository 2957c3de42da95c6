// Uses winnav as a library: loads the scans of a split, steps the simulator by hand, then runs a
// trained agent from its run folder. Usage: consumer ROOT RUN_FOLDER SPLIT. Prints one line per
// part; exits non-zero with winnav's error on bad input.
#include <cstdio>
#include <exception>

#include "winnav/eval/TaskData.h"
#include "winnav/sim/BatchEnv.h"
#include "winnav/train/AgentTrainer.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: consumer ROOT RUN_FOLDER SPLIT\n");
    return 2;
  }
  try {
    using namespace winnav;
    const eval::TaskData data = eval::TaskData::load(argv[1], io::Task::kR2R, argv[3]);
    std::printf("loaded %zu episodes over %d scans\n", data.episodes.size(), data.graphs.numScans());

    sim::EnvConfig config;
    config.batchSize = 1;
    sim::BatchEnv env(data.graphs, *data.tables, config);
    env.reset({&data.episodes[0]});
    const graph::NodeId start = env.observation().node[0];
    const int32_t teacher = env.observation().teacherAction[0];
    env.step(&teacher);
    const graph::NavGraph& g = data.graphs.graph(data.episodes[0].scanIndex);
    std::printf("stepped %s -> %s (teacher action %d)\n", g.viewpointId(start).c_str(),
                g.viewpointId(env.observation().node[0]).c_str(), teacher);

    const auto predictions = train::runTrainedAgent(argv[1], argv[2], argv[3]);
    const auto& first = predictions.front().trajectory;
    std::printf("trained agent: %zu trajectories; the first goes %s -> %s in %zu points\n", predictions.size(),
                first.front().viewpoint.c_str(), first.back().viewpoint.c_str(), first.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
