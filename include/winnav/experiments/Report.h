#pragma once
/// `winnav report`: one self-contained HTML page (and its Markdown) from run folders, for a
/// person to look at: the agents' results table (mean ± std over seeds), learning curves from
/// log.jsonl, the Locality Predictor's scores and maps predicted next to the ground truth, the
/// room-adjacency heat maps of the worlds, and a few val_unseen episodes per agent drawn on the
/// floor plan (procedural world) or the top-down navigation graph (Matterport3D) with the
/// instruction, the outcome and, for WIN agents, the locality map the agent predicted at the
/// start.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace winnav::experiments {

struct ReportConfig {
  /// Run folders (winnav train, winnav locality train), folders holding them (a demo's output,
  /// a folder of runs), dataset roots (their Locality Knowledge: adjacency heat maps) and
  /// results files (docs/results/NAME.json: their tables and a bar chart of each).
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path out;  ///< OUT/index.html, OUT/report.md
  int32_t episodes = 3;       ///< val_unseen episodes drawn per agent (0: none)
  int32_t localityViews = 3;  ///< viewpoints per predictor drawn next to their ground truth
};

struct ReportResult {
  std::filesystem::path html, markdown;
  int32_t agentRuns = 0, localityRuns = 0, worlds = 0, resultsFiles = 0;
  int32_t tables = 0, images = 0;  ///< what the page holds (images: pictures and charts)
};

/// Writes the report. Throws Error naming the input that does not exist or holds no run and no
/// dataset root, a file that is not a results file, or a run folder's or results file's
/// malformed file and field.
ReportResult writeReport(const ReportConfig& config, const std::function<void(const std::string&)>& progress);

}  // namespace winnav::experiments
