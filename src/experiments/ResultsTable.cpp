#include "winnav/experiments/ResultsTable.h"

#include <cmath>

namespace winnav::experiments {

const std::vector<std::string> kResultMetrics = {"tl", "ne", "sr", "spl", "ndtw"};

void ResultRow::add(const train::AgentScores& scores) {
  for (const std::string& m : kResultMetrics) values[scores.split][m].push_back(scores.get(m));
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

Table resultsTable(const std::vector<ResultRow>& rows, const std::vector<std::string>& splits) {
  Table table{{"agent"}, {}};
  for (const std::string& sp : splits) {
    for (const std::string& m : kResultMetrics) {
      std::string name = m == "ndtw" ? "nDTW" : m == "tl" ? "TL" : m == "ne" ? "NE" : m == "sr" ? "SR" : "SPL";
      table.header.push_back(sp + " " + name);
    }
  }
  for (const ResultRow& r : rows) {
    std::vector<std::string> line{r.label};
    for (const std::string& sp : splits) {
      for (const std::string& m : kResultMetrics) {
        const auto it = r.values.find(sp);
        line.push_back(it == r.values.end() ? "-" : meanStd(it->second.at(m), m == "tl" || m == "ne" ? 2 : 1));
      }
    }
    table.rows.push_back(line);
  }
  return table;
}

}  // namespace winnav::experiments
