#include "winnav/experiments/ResultsTable.h"

#include <cctype>
#include <cmath>

namespace winnav::experiments {

const std::vector<std::string> kResultMetrics = {"tl", "ne", "sr", "spl", "ndtw"};

const std::vector<std::string>& resultMetrics(io::Task task) {
  static const std::vector<std::string> kReverie = {"sr", "osr", "spl", "rgs", "rgspl"};
  return task == io::Task::kReverie ? kReverie : kResultMetrics;
}

std::string metricLabel(const std::string& m) {
  if (m == "ndtw") return "nDTW";
  if (m == "rgspl") return "RGSPL";
  std::string up = m;
  for (char& ch : up) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return up;
}

void ResultRow::add(const train::AgentScores& scores) {
  for (const std::string& m : resultMetrics(scores.task)) values[scores.split][m].push_back(scores.get(m));
}

MeanStd sampleMeanStd(const std::vector<double>& values) {
  MeanStd s;
  for (double x : values) s.mean += x;
  s.mean /= static_cast<double>(values.size());
  if (values.size() < 2) return s;
  double var = 0;
  for (double x : values) var += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(var / static_cast<double>(values.size() - 1));
  return s;
}

std::string meanStd(const std::vector<double>& values, int digits) {
  const MeanStd s = sampleMeanStd(values);
  if (values.size() < 2) return fixed(s.mean, digits);
  return fixed(s.mean, digits) + " ± " + fixed(s.std, digits);
}

Table resultsTable(const std::vector<ResultRow>& rows, const std::vector<std::string>& splits, io::Task task) {
  const std::vector<std::string>& metrics = resultMetrics(task);
  Table table{{"agent"}, {}};
  for (const std::string& sp : splits) {
    for (const std::string& m : metrics) table.header.push_back(sp + " " + metricLabel(m));
  }
  for (const ResultRow& r : rows) {
    std::vector<std::string> line{r.label};
    for (const std::string& sp : splits) {
      const auto it = r.values.find(sp);
      for (const std::string& m : metrics) {
        if (it == r.values.end() || it->second.count(m) == 0) {
          line.push_back("-");
        } else {
          line.push_back(meanStd(it->second.at(m), m == "tl" || m == "ne" ? 2 : 1));
        }
      }
    }
    table.rows.push_back(line);
  }
  return table;
}

}  // namespace winnav::experiments
