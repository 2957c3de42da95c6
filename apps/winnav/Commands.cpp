#include "Commands.h"
#include "winnav/train/AgentTrainer.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "winnav/agents/RuleAgents.h"
#include "winnav/bench/Benchmarks.h"
#include "winnav/core/Error.h"
#include "winnav/core/Paths.h"
#include "winnav/eval/Evaluator.h"
#include "winnav/graph/GraphSet.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/sim/CandidateTable.h"

namespace winnav::cli {

void printTable(const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width(header.size());
  for (size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string out;
    for (size_t c = 0; c < cells.size(); ++c) {
      const std::string pad(width[c] - cells[c].size(), ' ');
      out += (c == 0 ? cells[c] + pad : pad + cells[c]) + (c + 1 < cells.size() ? "  " : "");
    }
    std::cout << out << '\n';
  };
  line(header);
  size_t total = 0;
  for (size_t w : width) total += w + 2;
  std::cout << std::string(total - 2, '-') << '\n';
  for (const auto& row : rows) line(row);
}

std::string fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

namespace {

using Json = nlohmann::ordered_json;  // keys print in the documented order

Json summaryJson(const eval::EvalReport& report) {
  Json out = Json::object();
  for (const auto& [key, value] : report.summary()) out[key] = value;
  return out;
}

}  // namespace

std::string resolveDataRoot(const std::string& given) {
  if (!given.empty()) return given;
  const auto shared = sharedDataDir();
  WINNAV_CHECK(shared.has_value(),
               "no --data given and no shared Matterport3D data at ../shared/data/mp3d");
  return (*shared / "mp3d").string();
}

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
  const eval::TaskData data = eval::TaskData::load(root, task, o.split);
  std::vector<eval::Prediction> predictions;
  if (!o.run.empty()) {
    WINNAV_CHECK(task == io::Task::kR2R, "agent run --run: trained agents navigate R2R instructions (--task r2r)");
    predictions = train::runTrainedAgent(root, o.run, o.split, o.map);
  } else {
    predictions = agents::runRuleAgent(agents::parseRuleAgent(o.agent), data, o.seed);
  }
  eval::writeSubmission(o.out, predictions, data.episodes, data.graphs);
  std::cerr << "wrote " << predictions.size() << " trajectories to " << o.out << '\n';
}

void evaluate(const EvalOptions& o) {
  const io::Task task = io::parseTask(o.task);
  const eval::TaskData data = eval::TaskData::load(resolveDataRoot(o.data), task, o.split);
  const auto predictions = eval::readSubmission(o.preds);
  const eval::EvalReport report = eval::evaluate(data.episodes, data.graphs, predictions,
                                                 data.objects ? &*data.objects : nullptr, o.preds);
  if (!o.perEpisode.empty()) {
    std::ofstream out(o.perEpisode);
    WINNAV_CHECK(out.good(), o.perEpisode, ": cannot open for writing");
    for (const auto& r : report.episodes) {
      Json line = {{"instr_id", r.instrId}};
      for (const auto& [key, value] : eval::EvalReport::values(task, r)) line[key] = value;
      out << line.dump() << '\n';
    }
  }
  if (o.json) {
    std::cout << summaryJson(report).dump() << '\n';
    return;
  }
  std::vector<std::string> header{"split"};
  std::vector<std::string> row{o.split + " (" + std::to_string(report.episodes.size()) + ")"};
  for (const auto& [key, value] : report.summary()) {
    header.push_back(key);
    row.push_back(fixed(value));
  }
  printTable(header, {row});
}

void baselines(const BaselinesOptions& o) {
  const std::string root = resolveDataRoot(o.data);
  io::DatasetPaths::open(root);  // a bad root is reported before any progress output
  Json all = Json::object();
  for (const io::Task task : {io::Task::kR2R, io::Task::kReverie}) {
    std::cerr << "loading " << io::taskName(task) << " " << o.split << " from " << root << " ...\n";
    const eval::TaskData data = eval::TaskData::load(root, task, o.split);
    std::vector<std::string> header{"agent"};
    std::vector<std::vector<std::string>> rows;
    for (const auto agent :
         {agents::RuleAgent::kShortest, agents::RuleAgent::kRandom, agents::RuleAgent::kStop}) {
      const auto preds = agents::runRuleAgent(agent, data, o.seed);
      const auto report =
          eval::evaluate(data.episodes, data.graphs, preds, data.objects ? &*data.objects : nullptr,
                         agents::ruleAgentName(agent));
      all[io::taskName(task)][agents::ruleAgentName(agent)] = summaryJson(report);
      std::vector<std::string> row{agents::ruleAgentName(agent)};
      for (const auto& [key, value] : report.summary()) {
        if (rows.empty() && header.size() <= report.summary().size()) header.push_back(key);
        row.push_back(fixed(value));
      }
      rows.push_back(row);
    }
    if (!o.json) {
      std::cout << "\n"
                << (task == io::Task::kR2R ? "R2R" : "REVERIE") << " " << o.split << ": "
                << data.episodes.size() << " instructions in " << data.graphs.numScans()
                << " scans (rates in %, lengths in m)\n";
      printTable(header, rows);
    }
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
  std::cout << "all scans: " << r.allScansNodes << " nodes loaded with distance tables in "
            << fixed(r.allScansLoadMs, 0) << " ms; tables " << fixed(r.allScansTableMb, 1)
            << " MB; process peak RSS " << fixed(r.allScansPeakRssMb, 1) << " MB\n";
  WINNAV_CHECK(r.maxMetricDiff < 1e-6, "bench eval: winnav and python metrics disagree by ",
               r.maxMetricDiff);
}

}  // namespace winnav::cli
