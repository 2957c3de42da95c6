// winnav-torch: the program with every command. The model groups register themselves, and the
// hooks that commands without a model call when an option asks for one run LibTorch here.
#include <optional>

#include "Commands.h"
#include "winnav/train/AgentTrainer.h"
#include "winnav/train/RoomClassifier.h"

namespace winnav::cli {

void registerModelGroups(CLI::App& app) {
  registerLocalityCommands(app);
  registerAgentCommands(app);
  registerDemoCommands(app);
  registerResultsCommands(app);
  registerInteropCommands(app);
}

void registerModelBenches(CLI::App& bench) {
  registerAgentBench(bench);
  registerLocalityBench(bench);
}

void handOverToOtherPrograms(int, char**) {}

RoomClassifierFns loadRoomClassifier(const std::filesystem::path& model) {
  const auto classifier = std::make_shared<train::RoomClassifier>(train::RoomClassifier::load(model));
  return {[classifier](const std::vector<world::ViewImage>& v) { return classifier->classify(v); },
          [classifier](const std::vector<std::vector<world::ViewImage>>& p) { return classifier->classifyBatch(p); }};
}

std::vector<eval::Prediction> trainedAgentPredictions(const std::string& root, const AgentRunOptions& a) {
  train::RunOverrides o;
  if (!a.map.empty()) o.map = train::parseMapSource(a.map);
  o.locality = a.locality;
  o.task = io::parseTask(a.task);
  o.instructions = train::parseInstructionSource(a.instructions);
  if (a.roomPriorEps > 0) o.roomPriorEps = a.roomPriorEps;
  o.stopNeedsMention = a.stopNeedsMention;
  return train::runTrainedAgent(root, a.run, a.split, o);
}

}  // namespace winnav::cli
