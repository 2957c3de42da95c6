#pragma once
// Internal to winnav_train: scoring a Locality Predictor against the prior-only and
// visible-only references (see LocalityTrainer.h) on a set of trajectories.
#include <filesystem>
#include <string>
#include <vector>

#include "LocalityData.h"
#include "winnav/models/LocalityPredictor.h"

namespace winnav::train::detail {

// Prior-only reference: per cell, how often the train maps hold the centre's own type, none,
// or another type, and the connected-adjacency neighbour type likeliest for each room type.
struct Prior {
  std::vector<double> same, none;          // [cells]
  std::vector<int64_t> bestNeighbour;      // [30] type index, or −1
  std::vector<double> bestNeighbourP;      // [30]
  int64_t fallbackType = 0;                // most frequent centre type
  int64_t predict(int64_t centreType, int64_t cell) const {
    const int64_t r = centreType >= 0 && centreType < kNumRoomTypes ? centreType : fallbackType;
    const double other = (1.0 - same[cell] - none[cell]) * bestNeighbourP[r];
    if (same[cell] >= none[cell] && same[cell] >= other) return r;
    if (none[cell] >= other) return kNoneClass;
    return bestNeighbour[r] >= 0 ? bestNeighbour[r] : r;
  }
};

/// The prior of the train paths' maps and the connected adjacency of the train scans.
Prior buildPrior(const std::filesystem::path& root, const LocalityWorld& w, const PathSplit& train);

/// The predictor and the three references on `trajectories` (greedy, no gradients). With
/// `pathOf` (each trajectory's path index, makeTrajectories), byPath holds the predictor's counts
/// per path; its ids and scans are the caller's to fill.
LocalityEvalReport evaluatePredictor(models::LocalityPredictor& net, const LocalityWorld& w, const Prior& prior,
                                     const std::vector<Trajectory>& trajectories, const std::string& splitName,
                                     const std::vector<int32_t>& pathOf = {});

}  // namespace winnav::train::detail
