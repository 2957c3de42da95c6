#pragma once
// The winnav CLI's command groups. Each group's register function adds its subcommands, flags
// and checks to the app and owns its option structs (captured by the callbacks); a callback
// calls the library and prints. Errors propagate as winnav::Error and are reported by main().
// Below: what more than one group uses.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "winnav/eval/Submission.h"
#include "winnav/features/SemanticSensor.h"
#include "winnav/knowledge/ImageKnowledge.h"
#include "winnav/knowledge/LocalityMap.h"
#include "winnav/world/WorldDataset.h"

namespace CLI {
class App;
}

namespace winnav::features {
class InMemoryStore;
}

namespace winnav::cli {

/// sim inspect, agent run, eval, baselines (Commands.cpp).
void registerSimCommands(CLI::App& app);
/// world generate | render | plan | calibrate | stats, and augment (WorldCommands.cpp).
void registerWorldCommands(CLI::App& app);
/// features build | train-cnn | eval-cnn | info | convert (FeatureCommands.cpp, CnnCommands.cpp).
void registerFeatureCommands(CLI::App& app);
/// features train-cnn | eval-cnn, added to the `features` group (CnnCommands.cpp).
void registerCnnCommands(CLI::App& features);
/// knowledge build | adjacency | map | score (KnowledgeCommands.cpp).
void registerKnowledgeCommands(CLI::App& app);
/// tokenize (TextCommands.cpp).
void registerTextCommands(CLI::App& app);
/// locality train | eval | show (LocalityCommands.cpp).
void registerLocalityCommands(CLI::App& app);
/// train (AgentCommands.cpp).
void registerAgentCommands(CLI::App& app);
/// demo (DemoCommands.cpp).
void registerDemoCommands(CLI::App& app);
/// results collect | table | readme | curves (ResultsCommands.cpp).
void registerResultsCommands(CLI::App& app);
/// The `bench` group's subcommands, each next to the commands it measures: env and eval
/// (Commands.cpp), features, agent, locality, world.
void registerSimBenches(CLI::App& bench);
void registerFeatureBench(CLI::App& bench);
void registerAgentBench(CLI::App& bench);
void registerLocalityBench(CLI::App& bench);
void registerWorldBench(CLI::App& bench);

// Three programs are built from these groups (apps/winnav/CMakeLists.txt), each linking only
// what its commands need:
// - `winnav`, the one users run: sim, agent run of rule agents, eval, baselines, tokenize, bench
//   env|eval; no OpenCV, HDF5 or LibTorch, so these start in milliseconds;
// - `winnav-world`: and world, augment, knowledge (from labels), bench world (OpenCV);
// - `winnav-torch`: every command (HDF5, LibTorch).
// The first two hand any other command line, unchanged, to the program beside them that runs it
// (LeanProgram.cpp); they define the register functions of the groups they do not run as
// listings for --help.

/// locality, train, demo, results, export, import (features: registerFeatureCommands).
void registerModelGroups(CLI::App& app);
/// export | import (InteropCommands.cpp).
void registerInteropCommands(CLI::App& app);
/// bench agent | train | locality.
void registerModelBenches(CLI::App& bench);
/// In `winnav` and `winnav-world`: keeps argv for a later hand-over, and hands the whole command
/// line to the program that runs it at once when that is another (returns only when it is this
/// one). In winnav-torch: nothing.
void handOverToOtherPrograms(int argc, char** argv);

// What a command that needs no model calls when one of its options asks for a model: in
// winnav-torch these run LibTorch (ModelProgram.cpp); in the other programs each hands the
// command line to winnav-torch before anything is written (LeanProgram.cpp).

/// One panorama's room (region code, mean probability) and the same for a batch of panoramas.
struct RoomClassifierFns {
  knowledge::PanoramaClassifier classify;
  knowledge::PanoramaBatchClassifier classifyBatch;
};
RoomClassifierFns loadRoomClassifier(const std::filesystem::path& model);
/// `winnav agent run`'s flags.
struct AgentRunOptions {
  std::string agent = "shortest", data, task = "r2r", split = "val_unseen", out;
  std::string run, map;  ///< a trained agent's run folder (then --agent is ignored); map override
  std::string locality;  ///< another Locality Predictor run for a WIN agent
  std::string instructions = "as-given";  ///< what a trained agent reads
  double roomPriorEps = 0;                ///< > 0: a WIN agent's ε of the action fusion
  bool stopNeedsMention = false;          ///< REVERIE: stop only where a mentioned object is seen
  uint64_t seed = 0;
};

/// best.pt of `o.run` greedily on `o.split` of `root`, with the overrides `o` names (`map`: a
/// map source name, empty: the run's; `locality`: another predictor run, empty: the run's;
/// `instructions`: an instruction source name, train::InstructionSource; `roomPriorEps` > 0).
std::vector<eval::Prediction> trainedAgentPredictions(const std::string& root, const AgentRunOptions& o);

/// A left-aligned first column, right-aligned others, and a rule under the header (stdout).
void printTable(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);
/// One progress line to stderr: the library's progress callbacks.
void logLine(const std::string& line);
/// "what [####----] done/total" redrawn on a terminal; a line per quarter into a log file.
void countProgress(const char* what, int32_t done, int32_t total);
/// --data if given, else the shared Matterport3D data (../shared/data/mp3d); throws if neither.
std::string resolveDataRoot(const std::string& given);
/// A features argument: a file path as given, or a bare NAME for ROOT/features/NAME.hdf5 (empty
/// stays empty).
std::filesystem::path resolveFeatures(const std::string& root, const std::string& name);

// The commands the demo runs as its first steps (experiments::DemoSteps).
struct WorldGenerateOptions {
  std::string out;
  int32_t houses = 0;  ///< 0: the config's split sizes (default 60 / 10 / 10)
  bool force = false;  ///< clear an earlier world in `out` first
  world::WorldConfig world;
};
void worldGenerate(const WorldGenerateOptions& o);

struct FeaturesBuildOptions {
  std::string data, kind = "semantic", model;
  std::filesystem::path out;
  features::SemanticConfig semantic;
};
void featuresBuild(const FeaturesBuildOptions& o);

struct KnowledgeBuildOptions {
  std::string data, from = "labels", model, out;
  bool sweep = false;
  knowledge::ImageBuilderConfig images;  ///< --from images
  knowledge::LocalityMapConfig maps;
};
void knowledgeBuild(const KnowledgeBuildOptions& o);

/// CNN features of every viewpoint of a procedural root, and their extraction speed (CnnCommands.cpp).
std::unique_ptr<features::InMemoryStore> buildCnnStore(const std::string& data, const std::string& model);
void benchCnnExtraction(const std::string& data, const std::string& model, int32_t batchSize);

}  // namespace winnav::cli
