// The experiments module: the table layout every printed table and results.md share (exact
// bytes), mean ± std over seeds, the results table's columns, and the child-process job pool
// (log files, the failure naming the job and its log's last line).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "../TestUtil.h"
#include "winnav/core/Error.h"
#include "winnav/experiments/ResultsTable.h"
#include "winnav/experiments/Table.h"
#include "winnav/experiments/TrainJobs.h"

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
