// The experiments module: the table layout every printed table and results.md share (exact
// bytes), mean ± std over seeds, the results table's columns, and the child-process job pool
// (log files, the failure naming the job and its log's last line), and the results files
// collected from run folders (agents, and scored Locality Predictors) with the README blocks
// generated from them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "../TestUtil.h"
#include "winnav/core/Error.h"
#include "winnav/experiments/ResultsFile.h"
#include "winnav/experiments/ResultsTable.h"
#include "winnav/experiments/Table.h"
#include "winnav/experiments/TrainJobs.h"
#include "winnav/train/LocalityTrainConfig.h"

namespace winnav::experiments {
namespace {
namespace fs = std::filesystem;

TEST(Table, TextAlignsFirstColumnLeftAndTheOthersRight) {
  const Table t{{"agent", "sr"}, {{"shortest", "100.00"}, {"stop", "0.00"}}};
  EXPECT_EQ(t.text(),
            "agent         sr\n"
            "----------------\n"
            "shortest  100.00\n"
            "stop        0.00\n");
}

TEST(Table, MarkdownRightAlignsTheNumberColumns) {
  const Table t{{"agent", "SR"}, {{"TD-STP", "27.1 ± 1.9"}}};
  EXPECT_EQ(t.markdown(), "| agent | SR |\n|---|---:|\n| TD-STP | 27.1 ± 1.9 |\n");
}

TEST(Table, FixedRoundsLikePrintf) {
  EXPECT_EQ(fixed(2.345, 1), "2.3");
  EXPECT_EQ(fixed(12.5, 0), "12");
  EXPECT_EQ(fixed(-0.004), "-0.00");
}

TEST(ResultsTable, MeanStdIsTheSampleStdAndOneSeedPrintsTheValueAlone) {
  EXPECT_EQ(meanStd({30.0}, 1), "30.0");
  EXPECT_EQ(meanStd({1.0, 2.0, 3.0}, 2), "2.00 ± 1.00");
}

TEST(ResultsTable, ColumnsPerSplitAndADashWhereARowHasNoScores) {
  train::AgentScores seen;
  seen.split = "val_seen";
  seen.summary = {{"tl", 9.5}, {"ne", 7.25}, {"sr", 30.0}, {"spl", 28.0}, {"ndtw", 45.0}};
  ResultRow row{"TD-STP", {}};
  row.add(seen);
  const Table t = resultsTable({row, ResultRow{"random walk", {}}}, {"val_seen"});
  ASSERT_EQ(t.header, (std::vector<std::string>{"agent", "val_seen TL", "val_seen NE", "val_seen SR",
                                                 "val_seen SPL", "val_seen nDTW"}));
  EXPECT_EQ(t.rows[0], (std::vector<std::string>{"TD-STP", "9.50", "7.25", "30.0", "28.0", "45.0"}));
  EXPECT_EQ(t.rows[1], (std::vector<std::string>{"random walk", "-", "-", "-", "-", "-"}));
}

// A run folder as the trainer leaves it: config.json, last.json, sessions.jsonl, and either
// report.json (finished) or only validation lines in log.jsonl.
void writeRun(const fs::path& dir, const fs::path& data, uint64_t seed, double sr, bool finished) {
  fs::create_directories(dir);
  train::AgentTrainConfig c;
  c.seed = seed;
  c.rlWeight = 0.5;
  std::ofstream(dir / "config.json") << io::Json{{"train", c.toJson()}, {"data", data.string()}}.dump(1);
  std::ofstream(dir / "last.json") << io::Json{{"iteration", 3000}}.dump();
  // An unfinished run's first session (iterations 1..1000) ended before it wrote its line.
  const int first = finished ? 1 : 1001;
  std::ofstream(dir / "sessions.jsonl")
      << io::Json{{"first_iteration", first}, {"seconds", 600.0}, {"processes", 2}, {"threads", 1}}.dump() << "\n"
      << io::Json{{"first_iteration", 2001}, {"seconds", 300.0}, {"processes", 1}, {"threads", 1}}.dump() << "\n";
  auto scores = [&](const std::string& split, double value) {
    train::AgentScores s;
    s.split = split;
    s.episodes = 10;
    s.summary = {{"tl", 9.0}, {"ne", 6.0}, {"sr", value}, {"osr", value}, {"spl", value - 2},
                 {"ndtw", 50.0}, {"sdtw", 20.0}, {"cls", 40.0}};
    return s.toJson();
  };
  if (finished) {
    std::ofstream(dir / "report.json") << io::Json{{"val_seen", scores("val_seen", sr + 1)},
                                                   {"val_unseen", scores("val_unseen", sr)},
                                                   {"seconds", 1.0}}
                                              .dump();
  } else {
    std::ofstream log(dir / "log.jsonl");
    for (int k = 1; k <= 3; ++k) {
      log << io::Json{{"iteration", 1000 * k}, {"train", {{"loss", 1.0}}}}.dump() << "\n";
      log << io::Json{{"iteration", 1000 * k},
                      {"loss", 4.0 - k},
                      {"val_seen", scores("val_seen", sr + k)},
                      {"val_unseen", scores("val_unseen", k == 2 ? sr : sr - 5)},
                      {"seconds", 120.0 * k}}
                 .dump()
          << "\n";
    }
  }
}

TEST(ResultsFile, SeedsShareARowAndTheReadmeBlockIsGeneratedFromTheFile) {
  test::TempDir dir;
  fs::create_directories(dir.path() / "world");
  std::ofstream(dir.path() / "world" / "world.json") << "{}";
  writeRun(dir.path() / "a0", dir.path() / "world", 0, 40.0, true);
  writeRun(dir.path() / "a1", dir.path() / "world", 1, 44.0, true);
  writeRun(dir.path() / "b", dir.path() / "mp3d", 0, 30.0, false);
  const std::vector<RunRecord> runs = {readRunRecord(dir.path() / "a0", "TD-STP"),
                                       readRunRecord(dir.path() / "a1", "TD-STP"),
                                       readRunRecord(dir.path() / "b", "TD-STP + RL")};
  EXPECT_EQ(runs[0].world, "procedural");
  EXPECT_EQ(runs[2].world, "mp3d");
  EXPECT_DOUBLE_EQ(runs[0].minutes, 15.0);
  EXPECT_EQ(runs[0].cores, 2);
  // The missing session's time is log.jsonl's seconds at the iteration the next one resumed from.
  EXPECT_DOUBLE_EQ(runs[2].minutes, 17.0);
  // An unfinished run reports its best validation (val_unseen SPL), not its last.
  EXPECT_EQ(runs[2].scoresFrom, "log.jsonl@2000");
  EXPECT_DOUBLE_EQ(runs[2].valUnseen.get("sr"), 30.0);
  const io::Json j = resultsJson("main", "caption line", runs);
  ASSERT_EQ(j.at("rows").size(), 4u);  // two labels × two splits
  const io::Json& unseen = j.at("rows")[1];
  EXPECT_EQ(unseen.at("split"), "val_unseen");
  EXPECT_EQ(unseen.at("seeds"), io::Json::array({0, 1}));
  EXPECT_DOUBLE_EQ(unseen.at("sr").at("mean").get<double>(), 42.0);
  EXPECT_NEAR(unseen.at("sr").at("std").get<double>(), std::sqrt(8.0), 1e-12);
  EXPECT_DOUBLE_EQ(unseen.at("spl").at("mean").get<double>(), 40.0);
  EXPECT_EQ(unseen.at("iterations"), 3000);
  EXPECT_EQ(unseen.at("task"), "r2r");
  EXPECT_EQ(unseen.at("map"), "none");
  EXPECT_DOUBLE_EQ(unseen.at("recipe").at("rl_weight").get<double>(), 0.5);
  EXPECT_EQ(unseen.at("recipe").at("batch"), 16);  // 8 per process, 2 processes
  const std::string md = resultsMarkdown(j, "main.json");
  EXPECT_NE(md.find("| TD-STP | val_unseen | 3000 | 2 | 42.0 ± 2.8 | 40.0 ± 2.8 | 6.00 ± 0.00 | 50.0 ± 0.0 | 15 | 2 |"),
            std::string::npos)
      << md;

  // --keep: an earlier file's rows stay unless their label is collected again.
  const io::Json seedsOnly = resultsJson("main", "caption line", {runs[0], runs[1]});
  const io::Json merged = keepPreviousRows(j, "main.json", seedsOnly);
  ASSERT_EQ(merged.at("rows").size(), 4u);
  EXPECT_EQ(merged.at("rows")[0].at("label"), "TD-STP + RL");  // kept, first
  EXPECT_EQ(merged.at("rows")[2].at("label"), "TD-STP");       // collected now
  EXPECT_EQ(merged.at("rows")[2].at("seeds"), io::Json::array({0, 1}));
  const io::Json oneSeed = resultsJson("main", "caption line", {runs[0]});
  const io::Json replaced = keepPreviousRows(j, "main.json", oneSeed);
  ASSERT_EQ(replaced.at("rows").size(), 4u);  // TD-STP's two-seed rows gave way to the one-seed ones
  EXPECT_EQ(replaced.at("rows")[3].at("seeds"), io::Json::array({0}));
  io::Json otherExperiment = j;
  otherExperiment["experiment"] = "ablation";
  EXPECT_THAT(test::errorMessage([&] { keepPreviousRows(otherExperiment, "old.json", seedsOnly); }),
              test::HasSubstr("old.json: field 'experiment' is 'ablation', not 'main'"));
  io::Json otherTask = j;
  otherTask["rows"][0]["task"] = "reverie";
  EXPECT_THAT(test::errorMessage([&] { keepPreviousRows(otherTask, "old.json", seedsOnly); }),
              test::HasSubstr("old.json: rows[0] field 'task' is 'reverie'"));
  EXPECT_THAT(test::errorMessage([&] { keepPreviousRows(io::Json::object(), "old.json", seedsOnly); }),
              test::HasSubstr("old.json: field 'rows' is missing"));

  // The README block: rewritten from the file, then in step with it.
  fs::create_directories(dir.path() / "results");
  std::ofstream(dir.path() / "results" / "main.json") << j.dump();
  const fs::path readme = dir.path() / "README.md";
  std::ofstream(readme) << "# t\n\nbefore\n<!-- results:main -->\nold table\n<!-- /results:main -->\nafter\n";
  ReadmeUpdate u = updateReadmeTables(readme, dir.path() / "results", false);
  EXPECT_EQ(u.blocks, 1);
  EXPECT_EQ(u.stale, std::vector<std::string>{"main"});
  u = updateReadmeTables(readme, dir.path() / "results", true);
  std::ifstream in(readme);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "# t\n\nbefore\n<!-- results:main -->\n" + md + "<!-- /results:main -->\nafter\n");
  EXPECT_TRUE(updateReadmeTables(readme, dir.path() / "results", false).stale.empty());
  // A block whose file is missing, or that never closes, is named.
  std::ofstream(readme) << "<!-- results:gone -->\n<!-- /results:gone -->\n";
  EXPECT_NE(test::errorMessage([&] { updateReadmeTables(readme, dir.path() / "results", false); }).find("gone.json"),
            std::string::npos);
  std::ofstream(readme) << "<!-- results:main -->\n";
  EXPECT_NE(test::errorMessage([&] { updateReadmeTables(readme, dir.path() / "results", false); })
                .find("'main' has no <!-- /results:main -->"),
            std::string::npos);
  // A folder that is not a run is refused by name.
  EXPECT_NE(test::errorMessage([&] { readRunRecord(dir.path() / "results", "x"); }).find("config.json"),
            std::string::npos);
}

// results pick: a table of rows gathered from several results files stays generated: each row
// is its source's row, and once a source is collected again the README check names the row.
TEST(ResultsFile, PickedRowsAreCopiesOfTheirSourcesAndGoStaleWithThem) {
  test::TempDir dir;
  fs::create_directories(dir.path() / "world");
  std::ofstream(dir.path() / "world" / "world.json") << "{}";
  writeRun(dir.path() / "a", dir.path() / "world", 0, 40.0, true);
  writeRun(dir.path() / "b", dir.path() / "world", 1, 44.0, true);
  const fs::path results = dir.path() / "results";
  fs::create_directories(results);
  const io::Json seeds = resultsJson("seeds", "", {readRunRecord(dir.path() / "a", "TD-STP")});
  const io::Json stp = resultsJson("stp", "", {readRunRecord(dir.path() / "b", "WIN + STP")});
  std::ofstream(results / "seeds.json") << seeds.dump();
  std::ofstream(results / "stp.json") << stp.dump();

  // In the picks' order, one split, each row with its source's name.
  const io::Json picked = pickedResultsJson("standing", "headline", results,
                                            {{"stp", "WIN + STP", "val_unseen"}, {"seeds", "TD-STP", "val_unseen"}});
  ASSERT_EQ(picked.at("rows").size(), 2u);
  EXPECT_EQ(picked.at("experiment"), "standing");
  EXPECT_EQ(picked.at("rows")[0].at("label"), "WIN + STP");
  EXPECT_EQ(picked.at("rows")[0].at("from"), "stp");
  EXPECT_DOUBLE_EQ(picked.at("rows")[1].at("sr").at("mean").get<double>(), 40.0);
  io::Json row = picked.at("rows")[1];
  row.erase("from");
  EXPECT_EQ(row, seeds.at("rows")[1]);
  // Without a split, both of the label's rows.
  EXPECT_EQ(pickedResultsJson("standing", "", results, {{"seeds", "TD-STP", ""}}).at("rows").size(), 2u);

  // Picks that match nothing, repeat a row, or name a missing file or split are refused by name.
  EXPECT_THAT(test::errorMessage([&] { pickedResultsJson("s", "", results, {{"seeds", "VLN-BERT", ""}}); }),
              test::HasSubstr("seeds.json has no row labelled 'VLN-BERT' (its labels: 'TD-STP')"));
  EXPECT_THAT(test::errorMessage([&] {
                pickedResultsJson("s", "", results, {{"seeds", "TD-STP", ""}, {"seeds", "TD-STP", "val_seen"}});
              }),
              test::HasSubstr("row 'TD-STP' (val_seen) is picked twice"));
  EXPECT_THAT(test::errorMessage([&] { pickedResultsJson("s", "", results, {{"gone", "TD-STP", ""}}); }),
              test::HasSubstr("gone.json does not exist"));
  EXPECT_THAT(test::errorMessage([&] { pickedResultsJson("s", "", results, {{"seeds", "TD-STP", "test"}}); }),
              test::HasSubstr("split 'test' is not val_seen or val_unseen"));
  io::Json reverie = stp;
  for (io::Json& r : reverie["rows"]) r["task"] = "reverie";
  std::ofstream(results / "reverie.json") << reverie.dump();
  EXPECT_THAT(test::errorMessage([&] {
                pickedResultsJson("s", "", results, {{"seeds", "TD-STP", ""}, {"reverie", "WIN + STP", ""}});
              }),
              test::HasSubstr("of reverie.json is task 'reverie' and row 'TD-STP' is task 'r2r'"));

  // The README block of the gathered file renders, until a source changes under it.
  std::ofstream(results / "standing.json") << picked.dump();
  const fs::path readme = dir.path() / "README.md";
  std::ofstream(readme) << "<!-- results:standing -->\n<!-- /results:standing -->\n";
  EXPECT_EQ(updateReadmeTables(readme, results, true).blocks, 1);
  EXPECT_TRUE(updateReadmeTables(readme, results, false).stale.empty());
  io::Json recollected = seeds;
  recollected["rows"][1]["sr"]["mean"] = 41.0;
  std::ofstream(results / "seeds.json") << recollected.dump();
  EXPECT_THAT(test::errorMessage([&] { updateReadmeTables(readme, results, false); }),
              test::HasSubstr("standing.json: field 'rows'[1] ('TD-STP', val_unseen) differs from its source"));
  recollected["rows"].erase(1);
  std::ofstream(results / "seeds.json") << recollected.dump();
  EXPECT_THAT(test::errorMessage([&] { checkPickedRows(picked, "standing.json", results); }),
              test::HasSubstr("which no longer has that row"));
}

// --run-val-seen and --run-last: a run scored at the validation of its best val_seen SPL, or at
// its last, instead of at best.pt (chosen by val_unseen SPL); the seeds of a row share one choice.
TEST(ResultsFile, ARunCanBeScoredAtItsBestValSeenOrItsLastValidation) {
  test::TempDir dir;
  const fs::path run = dir.path() / "b";
  writeRun(run, dir.path() / "mp3d", 0, 30.0, true);  // report.json: val_unseen SR 30
  {
    // Validations at 1000..3000: val_unseen SPL peaks at 2000, val_seen SPL at 3000; 4000 is last.
    std::ofstream log(run / "log.jsonl");
    auto line = [&](int iteration, double seenSpl, double unseenSpl) {
      auto scores = [](const std::string& split, double spl) {
        train::AgentScores s;
        s.split = split;
        s.episodes = 10;
        s.summary = {{"tl", 9.0}, {"ne", 6.0}, {"sr", spl + 2}, {"osr", spl}, {"spl", spl},
                     {"ndtw", 50.0}, {"sdtw", 20.0}, {"cls", 40.0}};
        return s.toJson();
      };
      log << io::Json{{"iteration", iteration}, {"loss", 1.0}, {"val_seen", scores("val_seen", seenSpl)},
                      {"val_unseen", scores("val_unseen", unseenSpl)}, {"seconds", 60.0}}
                 .dump()
          << "\n";
    };
    line(1000, 20, 20);
    line(2000, 22, 28);
    line(3000, 26, 24);
    line(4000, 26, 22);  // a tie on val_seen keeps the earlier validation
  }
  const RunRecord best = readRunRecord(run, "best");
  const RunRecord seen = readRunRecord(run, "seen", RunScores::kBestValSeen);
  const RunRecord last = readRunRecord(run, "last", RunScores::kLast);
  EXPECT_EQ(best.scoresFrom, "report.json");
  EXPECT_DOUBLE_EQ(best.valUnseen.get("sr"), 30.0);
  EXPECT_EQ(seen.scoresFrom, "log.jsonl@3000 (best val_seen SPL)");
  EXPECT_DOUBLE_EQ(seen.valUnseen.get("spl"), 24.0);
  EXPECT_DOUBLE_EQ(seen.valSeen.get("spl"), 26.0);
  EXPECT_EQ(last.scoresFrom, "log.jsonl@4000 (last validation)");
  EXPECT_DOUBLE_EQ(last.valUnseen.get("spl"), 22.0);
  // A run that has not finished follows its own rule, config.json's "select".
  fs::remove(run / "report.json");
  EXPECT_EQ(readRunRecord(run, "x").scoresFrom, "log.jsonl@2000");
  io::Json config = io::readJsonFile(run / "config.json");
  config["train"]["select"] = "val_seen";
  std::ofstream(run / "config.json") << config.dump();
  EXPECT_EQ(readRunRecord(run, "x").scoresFrom, "log.jsonl@3000");
  // Seeds of one label must share one choice.
  RunRecord mixed = seen;
  mixed.label = "best";
  EXPECT_THAT(test::errorMessage([&] { resultsJson("sel", "c", {best, mixed}); }),
              test::HasSubstr("the seeds of 'best' are scored at different validations"));
  const io::Json j = resultsJson("sel", "c", {best, seen, last});
  EXPECT_EQ(j.at("rows").size(), 6u);
  EXPECT_EQ(j.at("rows")[3].at("scores_from"), io::Json::array({"log.jsonl@3000 (best val_seen SPL)"}));
}

// --rescored: a finished run's best.pt scored again under overrides (`agent run`, then `eval
// --json` per split) keeps the run's recipe, minutes and seed and takes the files' scores.
TEST(ResultsFile, RescoredRunsTakeTheirScoresFromEvalFiles) {
  test::TempDir dir;
  writeRun(dir.path() / "a", dir.path() / "mp3d", 3, 40.0, true);
  auto evalFile = [&](const std::string& name, const std::string& split, double sr, const std::string& task) {
    const fs::path f = dir.path() / name;
    std::ofstream(f) << io::Json{{"tl", 9.0}, {"ne", 6.0}, {"sr", sr},  {"osr", sr},   {"spl", sr - 1},
                                 {"ndtw", 50.0}, {"sdtw", 20.0}, {"cls", 40.0}, {"task", task}, {"split", split},
                                 {"episodes", 7}}
                            .dump();
    return f;
  };
  const fs::path seen = evalFile("seen.json", "val_seen", 31.0, "r2r");
  const fs::path unseen = evalFile("unseen.json", "val_unseen", 33.0, "r2r");
  const RunRecord own = readRunRecord(dir.path() / "a", "own map");
  const RunRecord again = rescoredRunRecord(own, seen, unseen);
  EXPECT_DOUBLE_EQ(again.valSeen.get("sr"), 31.0);
  EXPECT_DOUBLE_EQ(again.valUnseen.get("spl"), 32.0);
  EXPECT_EQ(again.valUnseen.episodes, 7);
  EXPECT_EQ(again.scoresFrom, seen.string() + "," + unseen.string());
  const io::Json j = resultsJson("eps", "c", {own, again});
  ASSERT_EQ(j.at("rows").size(), 2u);  // one label: the two records are seeds of one row
  RunRecord relabelled = again;
  relabelled.label = "eps 1";
  const io::Json two = resultsJson("eps", "c", {own, relabelled});
  ASSERT_EQ(two.at("rows").size(), 4u);
  EXPECT_DOUBLE_EQ(two.at("rows")[3].at("sr").at("mean").get<double>(), 33.0);
  EXPECT_EQ(two.at("rows")[3].at("seeds"), io::Json::array({3}));
  EXPECT_DOUBLE_EQ(two.at("rows")[3].at("minutes").get<double>(), two.at("rows")[1].at("minutes").get<double>());
  // Swapped splits, another task and a missing metric are named with their file.
  EXPECT_THAT(test::errorMessage([&] { rescoredRunRecord(own, unseen, seen); }),
              test::HasSubstr(unseen.string() + ": field 'split' is 'val_unseen', but it stands for val_seen"));
  const fs::path reverie = evalFile("rev.json", "val_unseen", 10.0, "reverie");
  EXPECT_THAT(test::errorMessage([&] { rescoredRunRecord(own, seen, reverie); }), test::HasSubstr(reverie.string()));
  std::ofstream(dir.path() / "short.json") << io::Json{{"split", "val_unseen"}, {"episodes", 3}}.dump();
  EXPECT_THAT(test::errorMessage([&] { rescoredRunRecord(own, seen, dir.path() / "short.json"); }),
              test::HasSubstr("short.json"));

  // A map ablation: the map `agent run --map` was given becomes the row's map, so a WIN run's
  // rows on other maps are rows of their own; an agent that reads no map takes none.
  EXPECT_EQ(again.map, "none");
  EXPECT_THAT(test::errorMessage([&] { rescoredRunRecord(own, seen, unseen, "gt"); }),
              test::HasSubstr("a tdstp run, which reads no locality map"));
  writeRun(dir.path() / "w", dir.path() / "mp3d", 0, 41.0, true);
  train::AgentTrainConfig c;
  c.agent = models::AgentKind::kWinStp;
  std::ofstream(dir.path() / "w" / "config.json")
      << io::Json{{"train", c.toJson()}, {"data", (dir.path() / "mp3d").string()}}.dump(1);
  const RunRecord win = readRunRecord(dir.path() / "w", "WIN");
  EXPECT_EQ(win.map, "predicted");
  EXPECT_EQ(rescoredRunRecord(win, seen, unseen).map, "predicted");
  const RunRecord shuffled = rescoredRunRecord(win, seen, unseen, "random-dir");
  EXPECT_EQ(shuffled.map, "random-dir");
  EXPECT_THAT(test::errorMessage([&] { rescoredRunRecord(win, seen, unseen, "shuffled"); }),
              test::HasSubstr("unknown map source 'shuffled'"));
  const io::Json ablation = resultsJson("ablation", "c", {win, shuffled});
  ASSERT_EQ(ablation.at("rows").size(), 4u);
  EXPECT_EQ(ablation.at("rows")[0].at("map"), "predicted");
  EXPECT_EQ(ablation.at("rows")[3].at("map"), "random-dir");
  EXPECT_DOUBLE_EQ(ablation.at("rows")[3].at("sr").at("mean").get<double>(), 33.0);
}

// A predictor run folder as `locality train` leaves it (config.json, one log line per epoch)
// and a `locality eval --json` file that names it.
void writeLocalityRun(const fs::path& run, const fs::path& data, uint64_t seed, int32_t grid) {
  fs::create_directories(run);
  train::LocalityTrainConfig c;
  c.seed = seed;
  c.grid = grid;
  c.threads = 1;
  c.init = "/runs/proc/best.pt";
  std::ofstream(run / "config.json") << io::Json{{"train", c.toJson()}, {"data", data.string()}}.dump(1);
  std::ofstream log(run / "log.jsonl");
  for (int e = 1; e <= 2; ++e) log << io::Json{{"epoch", e}, {"seconds", 90.0}}.dump() << "\n";
}
void writeLocalityEval(const fs::path& file, const fs::path& run, const fs::path& data, double miou) {
  auto m = [](double accuracy, double hidden, double iou) {
    return io::Json{{"accuracy", accuracy}, {"hidden_accuracy", hidden}, {"miou", iou}, {"cells", 10}, {"hidden_cells", 2}};
  };
  std::ofstream(file) << io::Json{{"run", run.string()},
                                  {"data", data.string()},
                                  {"labels", "nearest"},
                                  {"split", "val_unseen"},
                                  {"trajectories", 3},
                                  {"steps", 9},
                                  {"predictor", m(0.8, 0.7, miou)},
                                  {"prior_only", m(0.7, 0.6, 0.35)},
                                  {"visible_only", m(0.75, 0.6, 0.4)},
                                  {"prior_only_true_room", m(0.79, 0.62, 0.66)}}
                             .dump();
}

TEST(ResultsFile, ScoredPredictorsMakeLocalityRows) {
  test::TempDir dir;
  const fs::path proc = dir.path() / "world", mp3d = dir.path() / "mp3d";
  fs::create_directories(proc);
  std::ofstream(proc / "world.json") << "{}";
  writeLocalityRun(dir.path() / "p0", proc, 0, 5);
  writeLocalityRun(dir.path() / "p1", proc, 1, 5);
  writeLocalityEval(dir.path() / "e0.json", dir.path() / "p0", mp3d, 0.50);
  writeLocalityEval(dir.path() / "e1.json", dir.path() / "p1", mp3d, 0.60);
  const std::vector<LocalityRecord> records = {readLocalityRecord(dir.path() / "e0.json", "procedural 1k"),
                                               readLocalityRecord(dir.path() / "e1.json", "procedural 1k")};
  EXPECT_EQ(records[0].world, "mp3d");
  EXPECT_EQ(records[0].trainWorld, "procedural");
  EXPECT_EQ(records[0].epochs, 2);
  EXPECT_DOUBLE_EQ(records[0].minutes, 3.0);
  EXPECT_DOUBLE_EQ(records[0].miou, 50.0);
  const io::Json j = localityResultsJson("loc", "caption", records);
  ASSERT_EQ(j.at("rows").size(), 1u);  // two seeds of one row
  const io::Json& row = j.at("rows")[0];
  EXPECT_EQ(row.at("task"), "locality");
  EXPECT_EQ(row.at("seeds"), io::Json::array({0, 1}));
  EXPECT_DOUBLE_EQ(row.at("miou").at("mean").get<double>(), 55.0);
  EXPECT_EQ(row.at("init"), "/runs/proc/best.pt");
  const std::string md = resultsMarkdown(j, "loc.json");
  EXPECT_NE(md.find("| procedural 1k | mp3d, nearest | val_unseen | 5×5 | 2 | 2 | 80.0 ± 0.0 | 70.0 ± 0.0 | "
                    "55.0 ± 7.1 | 35.0 ± 0.0 | 40.0 ± 0.0 | 3 | 1 |"),
            std::string::npos)
      << md;
  // An agent row in a locality file, a missing eval file, and an eval naming no run are named.
  io::Json mixed = j;
  mixed["rows"].push_back(mixed["rows"][0]);
  mixed["rows"][1]["task"] = "r2r";
  EXPECT_THAT(test::errorMessage([&] { resultsMarkdown(mixed, "loc.json"); }),
              test::HasSubstr("loc.json: field 'rows'[1]: field 'task': 'r2r'"));
  EXPECT_THAT(test::errorMessage([&] { readLocalityRecord(dir.path() / "none.json", "x"); }),
              test::HasSubstr("none.json: missing"));
  writeLocalityEval(dir.path() / "orphan.json", dir.path() / "gone", mp3d, 0.5);
  EXPECT_THAT(test::errorMessage([&] { readLocalityRecord(dir.path() / "orphan.json", "x"); }),
              test::HasSubstr("gone/config.json: missing"));
}

TEST(TrainJobsFiles, EveryJobWritesItsLogAndAFailureNamesItsLastLine) {
  test::TempDir dir;
  const fs::path sh = "/bin/sh";
  std::vector<TrainJob> jobs = {{"ok", dir.path() / "a", {"-c", "echo first; echo done"}},
                                {"broken", dir.path() / "b", {"-c", "echo 'bad input' >&2; exit 3"}}};
  std::vector<std::string> lines;
  const std::string message =
      test::errorMessage([&] { runTrainJobs(jobs, 2, sh, [&](const std::string& l) { lines.push_back(l); }); });
  EXPECT_THAT(message, test::HasSubstr("demo: broken failed: bad input (log: " +
                                       (dir.path() / "b" / "train.log").string() + ")"));
  std::ifstream log(dir.path() / "a" / "train.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "first\ndone\n");
  EXPECT_NE(std::find(lines.begin(), lines.end(), "  finished ok"), lines.end());
  EXPECT_NE(std::find(lines.begin(), lines.end(), "  FAILED broken"), lines.end());
}

}  // namespace
}  // namespace winnav::experiments
