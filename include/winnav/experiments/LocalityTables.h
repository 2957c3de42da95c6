#pragma once
/// The Locality Predictor's tables (`winnav locality train` and `locality eval`, the README's
/// predictor tables): the predictor next to its prior-only and visible-only references.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "winnav/experiments/Table.h"
#include "winnav/train/LocalityTrainer.h"

namespace winnav::experiments {

/// "<split>: N trajectories, N steps (percent; hidden = cells not visible from the viewpoint)"
std::string localityCaption(const train::LocalityEvalReport& report);

/// method, accuracy, hidden acc, mIoU in percent (1 decimal): the predictor, prior-only,
/// visible-only and prior-only given the true room.
Table localityTable(const train::LocalityEvalReport& report);

/// One row per ring of report.byRing: the known share, the predictor's accuracy, hidden-cell
/// accuracy and mIoU, and the accuracy and mIoU of the prior-only and visible-only references.
Table localityRingTable(const train::LocalityEvalReport& report);
/// localityTable's rows for each (grid size, report), with a first column "GxG".
Table localityGridTable(const std::vector<std::pair<int32_t, train::LocalityEvalReport>>& byGrid);

}  // namespace winnav::experiments
