#pragma once
/// The agents' results table (the README's main table, results.md of `winnav demo` and the row
/// `winnav train` prints): R2R metrics per split, mean ± std over seeds.
#include <map>
#include <string>
#include <vector>

#include "winnav/experiments/Table.h"
#include "winnav/train/AgentTrainer.h"

namespace winnav::experiments {

/// The metrics of the table, in column order: TL, NE (metres), SR, SPL, nDTW (percent).
extern const std::vector<std::string> kResultMetrics;
/// The table's metrics for a task: R2R kResultMetrics; REVERIE SR, OSR, SPL, RGS, RGSPL.
const std::vector<std::string>& resultMetrics(io::Task task);
/// A metric's column name ("nDTW", "RGSPL").
std::string metricLabel(const std::string& metric);

/// One row of the results table: per split and metric, one value per seed.
struct ResultRow {
  std::string label;
  std::map<std::string, std::map<std::string, std::vector<double>>> values;  ///< split -> metric -> seeds
  /// Appends the seed's value of every table metric of scores.task to `scores.split`.
  void add(const train::AgentScores& scores);
};

/// The mean of `values` (not empty) and their sample std (0 for a single value).
struct MeanStd {
  double mean = 0, std = 0;
};
MeanStd sampleMeanStd(const std::vector<double>& values);

/// "mean ± std" with `digits` decimals: the sample std over seeds; one seed gives the value alone.
std::string meanStd(const std::vector<double>& values, int digits);

/// Columns "agent", then "<split> TL" ... "<split> nDTW" per split (REVERIE: its metrics); a
/// split or metric a row has no scores for reads "-". TL and NE get 2 decimals, the rates 1.
Table resultsTable(const std::vector<ResultRow>& rows, const std::vector<std::string>& splits,
                   io::Task task = io::Task::kR2R);

}  // namespace winnav::experiments
