// `winnav results`: the results files under docs/results/ (experiments/ResultsFile.h) collected
// from run folders, printed as tables, written into the README, and drawn as learning curves.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <tuple>
#include <utility>
#include <vector>

#include "Commands.h"
#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/experiments/Report.h"
#include "winnav/experiments/ResultsFile.h"

namespace winnav::cli {
namespace {

struct CollectOptions {
  std::filesystem::path out;
  std::string experiment, caption;
  std::vector<std::string> runs;      ///< LABEL=RUN_DIR
  std::vector<std::string> runsValSeen, runsLast;  ///< LABEL=RUN_DIR, scored at another validation
  std::vector<std::string> rescored;  ///< LABEL=RUN_DIR:VAL_SEEN_EVAL:VAL_UNSEEN_EVAL
  std::vector<std::string> locality;  ///< LABEL=EVAL_JSON
  bool keep = false;
};

// LABEL=VALUE of --flag; throws naming the flag and the text.
std::pair<std::string, std::string> labelled(const std::string& spec, const std::string& flag,
                                             const std::string& value) {
  const size_t eq = spec.find('=');
  WINNAV_CHECK(eq != std::string::npos && eq > 0 && eq + 1 < spec.size(), "results collect: ", flag, " '", spec,
               "' is not LABEL=", value);
  return {spec.substr(0, eq), spec.substr(eq + 1)};
}

void collect(const CollectOptions& o) {
  const bool agents = !o.runs.empty() || !o.runsValSeen.empty() || !o.runsLast.empty() || !o.rescored.empty();
  WINNAV_CHECK(agents != !o.locality.empty(),
               "results collect: give --run, --run-val-seen, --run-last or --rescored (agent runs) or --locality "
               "(scored predictors), not both");
  const std::string experiment = o.experiment.empty() ? o.out.stem().string() : o.experiment;
  io::Json results;
  if (agents) {
    std::vector<experiments::RunRecord> records;
    using experiments::RunScores;
    for (const auto& [flag, specs, scores] : {std::tuple{"--run", &o.runs, RunScores::kBest},
                                              std::tuple{"--run-val-seen", &o.runsValSeen, RunScores::kBestValSeen},
                                              std::tuple{"--run-last", &o.runsLast, RunScores::kLast}}) {
      for (const std::string& spec : *specs) {
        const auto [label, dir] = labelled(spec, flag, "RUN_DIR");
        records.push_back(experiments::readRunRecord(dir, label, scores));
      }
    }
    for (const std::string& spec : o.rescored) {
      const char* form = "RUN_DIR:VAL_SEEN_EVAL:VAL_UNSEEN_EVAL[:MAP]";
      const auto [label, value] = labelled(spec, "--rescored", form);
      std::vector<std::string> parts;
      for (size_t from = 0;;) {
        const size_t colon = value.find(':', from);
        parts.push_back(value.substr(from, colon == std::string::npos ? std::string::npos : colon - from));
        if (colon == std::string::npos) break;
        from = colon + 1;
      }
      const bool empty = std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); });
      WINNAV_CHECK((parts.size() == 3 || parts.size() == 4) && !empty, "results collect: --rescored '", spec,
                   "' is not LABEL=", form);
      records.push_back(experiments::rescoredRunRecord(experiments::readRunRecord(parts[0], label), parts[1], parts[2],
                                                       parts.size() == 4 ? parts[3] : ""));
    }
    results = experiments::resultsJson(experiment, o.caption, records);
  } else {
    std::vector<experiments::LocalityRecord> records;
    for (const std::string& spec : o.locality) {
      const auto [label, file] = labelled(spec, "--locality", "EVAL_JSON");
      records.push_back(experiments::readLocalityRecord(file, label));
    }
    results = experiments::localityResultsJson(experiment, o.caption, records);
  }
  if (o.keep && std::filesystem::exists(o.out)) {
    results = experiments::keepPreviousRows(io::readJsonFile(o.out), o.out.string(), std::move(results));
  }
  writeFileAtomically(o.out, results.dump(1) + "\n");
  std::cout << experiments::resultsMarkdown(results, o.out.string());
  std::cout << "written to " << o.out.string() << " (" << results["rows"].size() << " rows)\n";
}

struct PickOptions {
  std::filesystem::path out, results = "docs/results";
  std::string experiment, caption, split;
  std::vector<std::string> rows;  ///< FROM=LABEL
};

void pick(const PickOptions& o) {
  std::vector<experiments::RowPick> picks;
  for (const std::string& spec : o.rows) {
    const size_t eq = spec.find('=');
    WINNAV_CHECK(eq != std::string::npos && eq > 0 && eq + 1 < spec.size(), "results pick: --row '", spec,
                 "' is not FROM=LABEL (FROM: a results file's name under ", o.results.string(), ")");
    picks.push_back({spec.substr(0, eq), spec.substr(eq + 1), o.split});
  }
  const std::string experiment = o.experiment.empty() ? o.out.stem().string() : o.experiment;
  const io::Json results = experiments::pickedResultsJson(experiment, o.caption, o.results, picks);
  writeFileAtomically(o.out, results.dump(1) + "\n");
  std::cout << experiments::resultsMarkdown(results, o.out.string());
  std::cout << "written to " << o.out.string() << " (" << results["rows"].size() << " rows)\n";
}

struct ReadmeOptions {
  std::filesystem::path readme = "README.md", results = "docs/results";
  bool check = false;
};

void readme(const ReadmeOptions& o) {
  const experiments::ReadmeUpdate u = experiments::updateReadmeTables(o.readme, o.results, !o.check);
  if (o.check) {
    WINNAV_CHECK(u.stale.empty(), o.readme.string(), ": ", u.stale.size(), " of ", u.blocks,
                 " results tables differ from their files under ", o.results.string(), " (first: '", u.stale.front(),
                 "'); run: winnav results readme");
    std::cout << o.readme.string() << ": all " << u.blocks << " results tables match " << o.results.string() << "\n";
    return;
  }
  std::cout << o.readme.string() << ": " << u.stale.size() << " of " << u.blocks << " results tables rewritten\n";
}

}  // namespace

void registerResultsCommands(CLI::App& app) {
  auto* group = app.add_subcommand("results", "Results files (docs/results/*.json), their tables and curves");
  group->require_subcommand(1);

  auto c = std::make_shared<CollectOptions>();
  auto* collectCmd = group->add_subcommand("collect", "Write a results file from agent run folders or scored predictors");
  collectCmd->add_option("--out", c->out, "results JSON to write (e.g. docs/results/r2r_main.json)")->required();
  collectCmd->add_option("--run", c->runs, "LABEL=RUN_DIR, once per agent run (runs sharing a label are seeds)");
  collectCmd->add_option("--run-val-seen", c->runsValSeen,
                         "LABEL=RUN_DIR, scored at the validation of its best val_seen SPL (log.jsonl) instead of "
                         "best.pt: the run as if val_unseen had played no part in choosing it");
  collectCmd->add_option("--run-last", c->runsLast, "LABEL=RUN_DIR, scored at its last validation (log.jsonl)");
  collectCmd->add_option("--rescored", c->rescored,
                         "LABEL=RUN_DIR:VAL_SEEN_EVAL:VAL_UNSEEN_EVAL[:MAP], once per run whose best.pt was run again "
                         "under overrides (agent run --map, --locality, --room-prior-eps; then winnav eval --json per "
                         "split); MAP: the --map it was run with, for the row's map field");
  collectCmd->add_option("--locality", c->locality,
                         "LABEL=EVAL_JSON, once per scored predictor (the output of winnav locality eval --json; "
                         "predictors sharing a label are seeds)");
  collectCmd->add_option("--experiment", c->experiment, "experiment name (default: the file's stem)");
  collectCmd->add_option("--caption", c->caption, "one line above the table");
  collectCmd->add_flag("--keep", c->keep,
                       "keep the rows of the existing --out whose label no --run has (runs whose folders are gone)");
  collectCmd->callback([c] { collect(*c); });

  auto p = std::make_shared<PickOptions>();
  auto* pickCmd = group->add_subcommand(
      "pick", "Write a results file of rows copied from other results files (a table that gathers several)");
  pickCmd->add_option("--out", p->out, "results JSON to write (e.g. docs/results/r2r_mp3d_standing.json)")->required();
  pickCmd->add_option("--row", p->rows,
                      "FROM=LABEL, once per row: the rows labelled LABEL in RESULTS/FROM.json, in this order")
      ->required();
  pickCmd->add_option("--split", p->split, "only the rows of this split (val_seen or val_unseen; default both)");
  pickCmd->add_option("--results", p->results, "folder of the results files")->capture_default_str();
  pickCmd->add_option("--experiment", p->experiment, "experiment name (default: the file's stem)");
  pickCmd->add_option("--caption", p->caption, "one line above the table");
  pickCmd->callback([p] { pick(*p); });

  auto table = std::make_shared<std::filesystem::path>();
  auto* tableCmd = group->add_subcommand("table", "Print a results file as a Markdown table");
  tableCmd->add_option("file", *table, "results JSON")->required();
  tableCmd->callback([table] {
    std::cout << experiments::resultsMarkdown(io::readJsonFile(*table), table->string());
  });

  auto r = std::make_shared<ReadmeOptions>();
  auto* readmeCmd = group->add_subcommand(
      "readme", "Regenerate the README's results tables (<!-- results:NAME --> blocks) from docs/results/NAME.json");
  readmeCmd->add_option("--readme", r->readme, "README to update")->capture_default_str();
  readmeCmd->add_option("--results", r->results, "folder of the results files")->capture_default_str();
  readmeCmd->add_flag("--check", r->check, "change nothing; fail when a table differs from its file");
  readmeCmd->callback([r] { readme(*r); });

  auto curves = std::make_shared<std::pair<std::filesystem::path, std::filesystem::path>>();
  auto* curvesCmd = group->add_subcommand("curves", "Draw a run's learning curves (val_unseen SR, train loss) to PNG");
  curvesCmd->add_option("--run", curves->first, "agent run folder")->required();
  curvesCmd->add_option("--out", curves->second, "PNG file")->required();
  curvesCmd->callback([curves] {
    experiments::drawRunCurves(curves->first, curves->second);
    std::cout << "learning curves of " << curves->first.string() << " written to " << curves->second.string() << "\n";
  });

  auto rep = std::make_shared<experiments::ReportConfig>();
  auto* reportCmd = app.add_subcommand(
      "report", "Write an HTML page (and Markdown) of run folders: tables, curves, maps, episodes on the plans");
  reportCmd->add_option("--runs", rep->inputs,
                        "run folders, folders of runs (a demo's --out), dataset roots or results files (docs/results/*.json)")
      ->required()
      ->expected(1, -1);
  reportCmd->add_option("--out", rep->out, "folder for index.html, report.md and img/")->required();
  reportCmd->add_option("--episodes", rep->episodes, "val_unseen episodes drawn per agent")->check(CLI::Range(0, 50));
  reportCmd->add_option("--locality-views", rep->localityViews, "viewpoints drawn per predictor")->check(CLI::Range(0, 50));
  reportCmd->callback([rep] {
    const experiments::ReportResult page = experiments::writeReport(*rep, logLine);
    std::printf(
        "report: %s (%d tables, %d pictures and charts; %d agent runs, %d predictor runs, %d worlds, %d results files) "
        "and %s\n",
        page.html.c_str(), page.tables, page.images, page.agentRuns, page.localityRuns, page.worlds, page.resultsFiles,
        page.markdown.c_str());
  });
}

}  // namespace winnav::cli
