// The two programs without LibTorch, from one file (WINNAV_TIER, apps/winnav/CMakeLists.txt):
// - tier 0, `winnav`, what users run: no OpenCV, no HDF5, no LibTorch; the simulator, the
//   metrics, the rule agents, the tokenizer;
// - tier 1, `winnav-world`: tier 0 plus the procedural world, the Locality Knowledge and the
//   pictures (OpenCV).
// Each lists the commands of the programs above it with their one-line descriptions, so `--help`
// shows every command, and runs them by handing the unchanged command line to that program
// beside it (execv: same process id, standard streams and exit status). A test checks that every
// program lists the same commands.
#include <dlfcn.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "Commands.h"

#ifndef WINNAV_TIER
#error "WINNAV_TIER must be 0 (winnav) or 1 (winnav-world)"
#endif

namespace winnav::cli {
namespace {

struct HandedCommand {
  const char* group;  ///< "" for a top-level command
  const char* name;
  const char* description;
  int tier;  ///< 1: winnav-world, 2: winnav-torch
};

constexpr HandedCommand kHandedCommands[] = {
    {"", "world", "The procedural world: generate, render, draw, compare", 1},
    {"", "augment", "Write augmented R2R paths or REVERIE items (--task) for the train scans of a dataset root", 1},
    {"", "knowledge", "Locality Knowledge: rooms, adjacency, locality maps", 1},
    {"bench", "world", "Houses generated per second and views rendered per second", 1},
    {"", "features", "View features: build, train the CNN, inspect, convert", 2},
    {"", "locality", "The Locality Predictor: train, evaluate, show", 2},
    {"", "train", "Train a navigation agent (IL + A2C) into a run folder", 2},
    {"", "demo", "The main job: world, features, knowledge, predictor, the four agents and the results table", 2},
    {"", "results", "Results files (docs/results/*.json), their tables and curves", 2},
    {"", "report", "Write an HTML page (and Markdown) of run folders: tables, curves, maps, episodes on the plans", 2},
    {"", "export", "Write a trained agent as a PyTorch state dict (torch.load reads it; BERT under Hugging Face names)", 2},
    {"", "import", "Read a PyTorch state dict (winnav export's, changed in Python) into a new agent run folder", 2},
    {"", "average", "Average the best.pt of agent runs of one start (seeds of a stage) into a new run folder", 2},
    {"bench", "features", "Feature store lookup latency and CNN extraction views/s", 2},
    {"bench", "train", "Real training iterations on a dataset root, timed by phase (default 20 iterations)", 2},
    {"bench", "agent", "Agent step latency (batch 1) and training episodes/s (batch 8)", 2},
    {"bench", "locality", "Locality Predictor step latency (batch 1) and throughput (batch 32)", 2},
};

constexpr const char* kPrograms[] = {"winnav", "winnav-world", "winnav-torch"};

char** gArgv = nullptr;

/// OpenBLAS, which OpenCV loads, starts a worker thread as it loads that spins on sched_yield
/// for its first ~0.1 s, taking the second core from commands that do no BLAS work. Its own
/// shutdown, which it also calls around fork, stops it (0.1 ms); where OpenBLAS is not loaded
/// (tier 0) or another BLAS is, the symbol is absent and nothing happens.
void stopBlasThreads() {
  using Shutdown = int (*)();
  if (auto* shutdown = reinterpret_cast<Shutdown>(dlsym(RTLD_DEFAULT, "blas_thread_shutdown_"))) shutdown();
}

[[noreturn]] void handOver(int tier) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path program = (ec ? std::filesystem::path(gArgv[0]) : self).parent_path() / kPrograms[tier];
  std::fflush(nullptr);
  execv(program.c_str(), gArgv);
  std::fprintf(stderr,
               "winnav: error: this command is run by %s, which cannot be started (%s); it is built beside "
               "winnav by scripts/build.sh (target %s)\n",
               program.c_str(), std::strerror(errno), kPrograms[tier]);
  std::exit(1);
}

/// The program above this one that runs the command a command line names (its first two words
/// that are not options), or −1 when this program runs it.
int handedTier(int argc, char** argv) {
  std::string words[2];
  int found = 0;
  for (int i = 1; i < argc && found < 2; ++i) {
    if (argv[i][0] == '-') break;  // options come after the command in winnav's grammar
    words[found++] = argv[i];
  }
  for (const HandedCommand& c : kHandedCommands) {
    if (c.tier <= WINNAV_TIER) continue;
    if (*c.group == '\0' ? words[0] == c.name : (words[0] == c.group && words[1] == c.name)) return c.tier;
  }
  return -1;
}

/// `group name` as a subcommand of `parent` that --help lists; command lines naming it were
/// handed over in main, so its callback is reached only by a parse that main did not foresee.
void addStub(CLI::App& parent, const char* group, const char* name) {
  for (const HandedCommand& c : kHandedCommands) {
    if (std::strcmp(c.group, group) == 0 && std::strcmp(c.name, name) == 0) {
      const int tier = c.tier;
      parent.add_subcommand(c.name, c.description)->callback([tier] { handOver(tier); });
    }
  }
}

}  // namespace

void handOverToOtherPrograms(int argc, char** argv) {
  gArgv = argv;
  const int tier = handedTier(argc, argv);
  if (tier > WINNAV_TIER) handOver(tier);
  stopBlasThreads();
}

#if WINNAV_TIER == 0
void registerWorldCommands(CLI::App& app) {
  addStub(app, "", "world");
  addStub(app, "", "augment");
}
void registerKnowledgeCommands(CLI::App& app) { addStub(app, "", "knowledge"); }
void registerWorldBench(CLI::App& bench) { addStub(bench, "bench", "world"); }
#endif
void registerFeatureCommands(CLI::App& app) { addStub(app, "", "features"); }
void registerModelGroups(CLI::App& app) {
  for (const char* name : {"locality", "train", "demo", "results", "report", "export", "import", "average"}) addStub(app, "", name);
}
void registerFeatureBench(CLI::App& bench) { addStub(bench, "bench", "features"); }
void registerModelBenches(CLI::App& bench) {
  for (const char* name : {"train", "agent", "locality"}) addStub(bench, "bench", name);
}

#if WINNAV_TIER == 1
RoomClassifierFns loadRoomClassifier(const std::filesystem::path&) { handOver(2); }
#endif

std::vector<eval::Prediction> trainedAgentPredictions(const std::string&, const AgentRunOptions&) {
  handOver(2);
}

}  // namespace winnav::cli
