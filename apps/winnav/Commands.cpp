// `winnav sim inspect`, `agent run`, `eval`, `baselines`, `bench env` and `bench eval`: the
// Matterport3D-exact benchmark, its agents and its metrics; and what every command group shares.
#include "Commands.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <future>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>

#include "winnav/agents/RuleAgents.h"
#include "winnav/bench/Benchmarks.h"
#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/core/Paths.h"
#include "winnav/core/ProgressBar.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/eval/RoomStops.h"
#include "winnav/experiments/Baselines.h"
#include "winnav/experiments/Table.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/sim/CandidateTable.h"

namespace winnav::cli {

void printTable(const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows) {
  std::cout << experiments::Table{header, rows}.text();
}

void logLine(const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); }

void countProgress(const char* what, int32_t done, int32_t total) {
  // The clock of the ETA restarts with each new piece of work (another label, or a count from 1).
  static std::string label;
  static std::chrono::steady_clock::time_point begin;
  if (label != what || done <= 1) {
    label = what;
    begin = std::chrono::steady_clock::now();
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  if (!isatty(fileno(stderr))) {  // a log file gets a line per quarter, not a redrawn bar
    if (done == total || (4 * done / total) != (4 * (done - 1) / total)) {
      std::fprintf(stderr, "%s: %d/%d  %s\n", what, done, total, etaText(elapsed, done, total - done).c_str());
    }
    return;
  }
  std::fprintf(stderr, "\r%s %s %d/%d  %s   ", what,
               progressBar(total > 0 ? static_cast<double>(done) / total : 1.0).c_str(), done, total,
               etaText(elapsed, done, total - done).c_str());
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

std::string resolveDataRoot(const std::string& given) {
  if (!given.empty()) return given;
  const auto shared = sharedDataDir();
  WINNAV_CHECK(shared.has_value(),
               "no --data given and no shared Matterport3D data at ../shared/data/mp3d");
  return (*shared / "mp3d").string();
}

std::filesystem::path resolveFeatures(const std::string& root, const std::string& name) {
  const std::filesystem::path p(name);
  if (name.empty() || p.has_parent_path() || p.has_extension()) return p;
  return std::filesystem::path(root) / "features" / (name + ".hdf5");
}

namespace {

using Json = nlohmann::ordered_json;  // keys print in the documented order

Json summaryJson(const std::vector<std::pair<std::string, double>>& summary) {
  Json out = Json::object();
  for (const auto& [key, value] : summary) out[key] = value;
  return out;
}

using experiments::fixed;

struct InspectOptions {
  std::string data, scan, viewpoint;
  double headingRad = 0, elevationRad = 0;
};

struct EvalOptions {
  std::string data, task = "r2r", split = "val_unseen", preds, perEpisode;
  bool json = false, rooms = false;
};

struct BaselinesOptions {
  std::string data, split = "val_unseen";
  uint64_t seed = 0;
  bool json = false;
};

struct BenchOptions {
  std::string data, split = "val_unseen";
  int32_t batchSize = 64, repeats = 3;
};

void simInspect(const InspectOptions& o) {
  const io::DatasetPaths paths = io::DatasetPaths::open(resolveDataRoot(o.data));
  const auto known = io::loadScanList(paths.scanList());
  WINNAV_CHECK(std::find(known.begin(), known.end(), o.scan) != known.end(),
               "--scan: unknown scan '", o.scan, "' (not in ", paths.scanList().string(), ")");
  const graph::GraphSet graphs = graph::GraphSet::load(paths, {o.scan});
  const graph::NavGraph& g = graphs.graph(0);
  const auto node = g.find(o.viewpoint);
  WINNAV_CHECK(node.has_value(), "--viewpoint: '", o.viewpoint,
               "' is not an included viewpoint of scan '", o.scan, "'");
  const sim::CandidateTable tables(graphs);
  const sim::ViewState state = sim::snapToView(*node, o.headingRad, o.elevationRad);
  Json out;
  out["viewIndex"] = state.viewIndex;
  out["heading"] = state.headingRad;
  out["elevation"] = state.elevationRad;
  Json nav = Json::array();
  nav.push_back({{"viewpointId", o.viewpoint},
                 {"relHeading", 0.0},
                 {"relElevation", 0.0},
                 {"relDistance", 0.0}});
  for (const auto& loc : tables.scan(0).navigable(*node, state.viewIndex)) {
    nav.push_back({{"viewpointId", g.viewpointId(loc.node)},
                   {"relHeading", loc.relHeadingRad},
                   {"relElevation", loc.relElevationRad},
                   {"relDistance", loc.relDistanceM}});
  }
  out["navigable"] = std::move(nav);
  Json cands = Json::array();
  for (const auto& cached : tables.scan(0).candidates(*node)) {
    const sim::Candidate c = sim::rebase(cached, state.headingRad);
    cands.push_back({{"viewpointId", g.viewpointId(c.node)},
                     {"pointId", c.pointId},
                     {"heading", c.headingRad},
                     {"elevation", c.elevationRad},
                     {"angularDistance", c.angularDistanceRad}});
  }
  out["candidates"] = std::move(cands);
  std::cout << out.dump(2) << '\n';
}

void agentRun(const AgentRunOptions& o) {
  const io::Task task = io::parseTask(o.task);
  const std::string root = resolveDataRoot(o.data);
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  paths.refuseInputAsOutput(o.out, "--out", {paths.episodes(task, o.split)});
  const eval::TaskData data = eval::TaskData::load(root, task, o.split);
  std::vector<eval::Prediction> predictions;
  if (!o.run.empty()) {
    predictions = trainedAgentPredictions(root, o);
  } else {
    WINNAV_CHECK(o.locality.empty(), "agent run: --locality needs a trained WIN agent (--run)");
    WINNAV_CHECK(o.roomPriorEps == 0, "agent run: --room-prior-eps needs a trained WIN agent (--run)");
    WINNAV_CHECK(!o.stopNeedsMention, "agent run: --stop-needs-mention needs a trained REVERIE agent (--run)");
    WINNAV_CHECK(o.instructions == "as-given", "agent run: --instructions ", o.instructions,
                 " needs a trained agent (--run); the rule-based agents read no instructions");
    predictions = agents::runRuleAgent(agents::parseRuleAgent(o.agent), data, o.seed);
  }
  eval::writeSubmission(o.out, predictions, data.episodes, data.graphs);
  std::cerr << "wrote " << predictions.size() << " trajectories to " << o.out << '\n';
}

void evaluate(const EvalOptions& o) {
  const io::Task task = io::parseTask(o.task);
  const std::string root = resolveDataRoot(o.data);
  if (!o.perEpisode.empty()) {
    const io::DatasetPaths paths = io::DatasetPaths::open(root);
    paths.refuseInputAsOutput(o.perEpisode, "--per-episode", {o.preds, paths.episodes(task, o.split)});
  }
  // The submission is parsed on the other core while the split and its graphs load (a third of
  // the command's time); its errors still come after the split's, from get().
  auto submission = std::async(std::launch::async, [&o] { return eval::readSubmission(o.preds); });
  const eval::TaskData data = eval::TaskData::load(root, task, o.split, eval::TaskData::Use::kScore);
  const auto predictions = submission.get();
  const eval::EvalReport report = eval::evaluate(data.episodes, data.graphs, predictions,
                                                 data.objects ? &*data.objects : nullptr, o.preds);
  std::optional<eval::RoomStopSummary> rooms;
  if (o.rooms) {
    const io::RoomLabels labels = io::loadRoomLabels(io::DatasetPaths::open(root).roomLabels());
    rooms = eval::summariseRoomStops(report, data.episodes, data.graphs, predictions, labels);
  }
  if (!o.perEpisode.empty()) {
    std::string lines;
    for (const auto& r : report.episodes) {
      Json line = {{"instr_id", r.instrId}};
      for (const auto& [key, value] : eval::EvalReport::values(task, r)) line[key] = value;
      lines += line.dump() + '\n';
    }
    writeFileAtomically(o.perEpisode, lines);  // all of it or, on a full disk, nothing and an error
  }
  if (o.json) {
    // What was scored beside the scores: `results collect --rescored` reads it back.
    Json j = summaryJson(report.summary());
    j["task"] = io::taskName(task);
    j["split"] = o.split;
    j["episodes"] = report.episodes.size();
    if (rooms) j["rooms"] = summaryJson(rooms->summary());
    std::cout << j.dump() << '\n';
    return;
  }
  std::vector<std::string> header{"split"};
  std::vector<std::string> row{o.split + " (" + std::to_string(report.episodes.size()) + ")"};
  for (const auto& [key, value] : report.summary()) {
    header.push_back(key);
    row.push_back(fixed(value));
  }
  printTable(header, {row});
  if (rooms) {
    std::cout << "\nwhere the agent stopped, against the room of the reference path's last viewpoint ("
              << rooms->episodes << " episodes with both rooms labelled, " << rooms->unlabelled
              << " without):\n";
    std::vector<std::string> roomsRow{row[0]};
    for (const auto& [key, value] : rooms->summary()) {
      if (key != "episodes") roomsRow.push_back(fixed(value));  // same_type, same_room, sr_in_room, sr_elsewhere
    }
    printTable({"split", "same room type %", "same room %", "SR in that room", "SR elsewhere"}, {roomsRow});
  }
}

/// The main job until the procedural world exists: every rule-based agent on R2R and REVERIE.
void baselines(const BaselinesOptions& o) {
  const std::string root = resolveDataRoot(o.data);
  io::DatasetPaths::open(root);  // a bad root is reported before any progress output
  Json all = Json::object();
  for (const io::Task task : {io::Task::kR2R, io::Task::kReverie}) {
    std::cerr << "loading " << io::taskName(task) << " " << o.split << " from " << root << " ...\n";
    const eval::TaskData data = eval::TaskData::load(root, task, o.split);
    const experiments::BaselinesTable b = experiments::runBaselines(data, o.seed);
    for (const auto& [agent, summary] : b.summaries) all[io::taskName(task)][agent] = summaryJson(summary);
    if (!o.json) std::cout << "\n" << b.caption << "\n" << b.table.text();
  }
  if (o.json) std::cout << all.dump(2) << '\n';
}

void benchEnv(const BenchOptions& o) {
  const auto r = bench::runEnvBench(resolveDataRoot(o.data), o.split, o.batchSize, o.repeats);
  std::cout << "environment: teacher rollouts over R2R " << o.split << " (" << r.episodes
            << " episodes, " << r.steps << " steps per pass, " << o.repeats << " passes)\n";
  printTable({"implementation", "steps/s", "ratio"},
             {{"winnav BatchEnv (batch " + std::to_string(r.batchSize) + ", cached tables)",
               fixed(r.batchedStepsPerS, 0), fixed(r.ratio, 1) + "x"},
              {"naive (per-step recomputation, allocation)", fixed(r.naiveStepsPerS, 0), "1.0x"}});
  std::cout << "trajectories identical: " << (r.trajectoriesMatch ? "yes" : "NO") << '\n';
  WINNAV_CHECK(r.trajectoriesMatch, "bench env: batched and naive environments disagree");
}

void benchEval(const BenchOptions& o) {
  const auto r = bench::runEvalBench(resolveDataRoot(o.data), o.split, o.repeats);
  std::cout << "evaluator: " << r.trajectories << " random-agent trajectories of R2R " << o.split
            << " (reference: " << r.python << " + networkx)\n";
  printTable({"stage", "winnav ms", "python ms", "ratio"},
             {{"score only", fixed(r.cppScoreMs, 1), fixed(r.pythonScoreMs, 1),
               fixed(r.scoreRatio, 1) + "x"},
              {"load + all-pairs + score", fixed(r.cppTotalMs, 1), fixed(r.pythonTotalMs, 1),
               fixed(r.totalRatio, 1) + "x"}});
  std::cout << "largest metric difference winnav vs python: " << r.maxMetricDiff << '\n';
  if (!r.processes.empty()) {
    // The last row is the Python reference; each ratio is its time over the row's.
    const double reference = r.processes.back().medianMs;
    std::cout << "\nwhole processes, start-up included (median of " << r.processes.back().runs << " runs):\n";
    std::vector<std::vector<std::string>> rows;
    for (const auto& p : r.processes) {
      rows.push_back({p.command, fixed(p.medianMs, 0), fixed(p.peakRssMb, 0), fixed(reference / p.medianMs, 1) + "x"});
    }
    printTable({"process", "wall ms", "peak RSS MiB", "python / it"}, rows);
  }
  std::cout << "all scans: " << r.allScansNodes << " nodes loaded with distance tables in "
            << fixed(r.allScansLoadMs, 0) << " ms; tables " << fixed(r.allScansTableMb, 1)
            << " MB; process peak RSS " << fixed(r.allScansPeakRssMb, 1) << " MB\n";
  WINNAV_CHECK(r.maxMetricDiff < 1e-6, "bench eval: winnav and python metrics disagree by ",
               r.maxMetricDiff);
}

}  // namespace

void registerSimCommands(CLI::App& app) {
  auto* sim = app.add_subcommand("sim", "Matterport3D-exact simulator tools");
  sim->require_subcommand(1);
  auto inspect = std::make_shared<InspectOptions>();
  auto* inspectCmd = sim->add_subcommand(
      "inspect", "Print the navigable locations and candidates of a state as JSON");
  inspectCmd->add_option("--data", inspect->data, "dataset root (default ../shared/data/mp3d)");
  inspectCmd->add_option("--scan", inspect->scan, "scan id")->required();
  inspectCmd->add_option("--viewpoint", inspect->viewpoint, "viewpoint id")->required();
  inspectCmd->add_option("--heading", inspect->headingRad, "heading, radians")->required();
  inspectCmd->add_option("--elevation", inspect->elevationRad, "elevation, radians")->required();
  inspectCmd->callback([inspect] { simInspect(*inspect); });

  auto* agent = app.add_subcommand("agent", "Run agents");
  agent->require_subcommand(1);
  auto run = std::make_shared<AgentRunOptions>();
  auto* runCmd = agent->add_subcommand("run", "Run a rule-based or trained agent and write a submission");
  runCmd->add_option("--run", run->run, "run folder of winnav train: run its best.pt (instead of --agent)");
  runCmd->add_option("--map", run->map, "override the run's map source: predicted | gt | random | random-dir")
      ->check(CLI::IsMember({"predicted", "gt", "random", "random-dir"}));
  runCmd->add_option("--locality", run->locality,
                     "override a WIN run's Locality Predictor: another locality train run of the same grid and cell");
  runCmd->add_option("--room-prior-eps", run->roomPriorEps,
                     "a WIN agent's epsilon of the action fusion, probabilities x (epsilon + q(a)), instead of its run's "
                     "(tuned on val_seen)")
      ->check(CLI::Range(1e-6, 100.0));
  runCmd->add_flag("--stop-needs-mention", run->stopNeedsMention,
                   "REVERIE: no stop where no object seen has a name (or category name) that the instruction "
                   "mentions; the agent searches on until one is seen or its actions run out");
  runCmd->add_option("--agent", run->agent, "shortest | random | stop")
      ->check(CLI::IsMember({"shortest", "random", "stop"}));
  runCmd->add_option("--instructions", run->instructions,
                     "what a trained agent reads: as-given | none ([CLS] [SEP]) | mismatched (another path's); "
                     "scored against the real paths, the language ablation")
      ->check(CLI::IsMember({"as-given", "none", "mismatched"}));
  runCmd->add_option("--data", run->data, "dataset root (default ../shared/data/mp3d)");
  runCmd->add_option("--task", run->task, "r2r | reverie")->check(CLI::IsMember({"r2r", "reverie"}));
  runCmd->add_option("--split", run->split, "split name");
  runCmd->add_option("--seed", run->seed, "random seed")->check(CLI::NonNegativeNumber);
  runCmd->add_option("--out", run->out, "submission file to write")->required();
  runCmd->callback([run] { agentRun(*run); });

  auto ev = std::make_shared<EvalOptions>();
  auto* evalCmd = app.add_subcommand("eval", "Score a submission with the official metrics");
  evalCmd->add_option("--data", ev->data, "dataset root (default ../shared/data/mp3d)");
  evalCmd->add_option("--task", ev->task, "r2r | reverie")->check(CLI::IsMember({"r2r", "reverie"}));
  evalCmd->add_option("--split", ev->split, "split name");
  evalCmd->add_option("--preds", ev->preds, "submission file")->required();
  evalCmd->add_flag("--json", ev->json, "print one JSON object instead of a table");
  evalCmd->add_option("--per-episode", ev->perEpisode, "write per-instruction metrics (JSONL)");
  evalCmd->add_flag("--rooms", ev->rooms,
                    "also: how often the last viewpoint lies in the room (and room type) of the reference goal, and SR by that "
                    "(a diagnosis from regions/vp2room_label.json, not an official metric)");
  evalCmd->callback([ev] { evaluate(*ev); });

  auto base = std::make_shared<BaselinesOptions>();
  auto* baseCmd = app.add_subcommand(
      "baselines", "Run every rule-based agent on R2R and REVERIE and print the metric tables");
  baseCmd->add_option("--data", base->data, "dataset root (default ../shared/data/mp3d)");
  baseCmd->add_option("--split", base->split, "split name");
  baseCmd->add_option("--seed", base->seed, "random seed")->check(CLI::NonNegativeNumber);
  baseCmd->add_flag("--json", base->json, "print JSON instead of tables");
  baseCmd->callback([base] { baselines(*base); });
}

void registerSimBenches(CLI::App& bench) {
  auto benchOpts = std::make_shared<BenchOptions>();  // one set of flags for both benchmarks
  for (const char* name : {"env", "eval"}) {
    auto* cmd = bench.add_subcommand(
        name, std::string(name) == "env"
                  ? "Batched environment steps/s against a naive environment"
                  : "Evaluator time against Python/networkx, and memory of all 90 scans");
    cmd->add_option("--data", benchOpts->data, "dataset root (default ../shared/data/mp3d)");
    cmd->add_option("--split", benchOpts->split, "R2R split");
    cmd->add_option("--repeats", benchOpts->repeats, "timed passes")->check(CLI::PositiveNumber);
    cmd->add_option("--batch", benchOpts->batchSize, "batch size (env)")->check(CLI::PositiveNumber);
    const std::string which = name;
    cmd->callback([benchOpts, which] { which == "env" ? benchEnv(*benchOpts) : benchEval(*benchOpts); });
  }
}

}  // namespace winnav::cli
