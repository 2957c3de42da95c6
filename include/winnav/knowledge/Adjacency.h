#pragma once
/// Room adjacency matrices over room types (paper Fig. 2, SPEC section 8): for every pair of
/// Matterport3D region types, how many room pairs of the train scans are connected, navigable
/// or visible (the flags of KnowledgeRelation), and their JSON files; viz/AdjacencyDrawing.h
/// draws them.
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "winnav/core/RoomTypes.h"
#include "winnav/knowledge/Knowledge.h"

namespace winnav::knowledge {

/// The three relation kinds of KnowledgeRelation.
enum class AdjacencyKind { kConnected, kNavigable, kVisible };
/// "connected", "navigable", "visible".
const char* adjacencyKindName(AdjacencyKind kind);
inline const std::vector<AdjacencyKind>& allAdjacencyKinds() {
  static const std::vector<AdjacencyKind> kinds = {
      AdjacencyKind::kConnected, AdjacencyKind::kNavigable, AdjacencyKind::kVisible};
  return kinds;
}

struct AdjacencyMatrices {
  std::vector<std::string> codes;  ///< the 30 region codes in roomTypeIndex order
  /// [30·30] row-major, symmetric: the number of unordered room pairs {A, B} with the flag
  /// where A has type i and B type j (a pair of two rooms of type i counts once, on [i, i]).
  std::vector<int64_t> connected, navigable, visible;
  std::vector<int64_t> rooms;  ///< [30] number of rooms of each type
  int32_t numScans = 0;        ///< scans of the knowledge that were counted

  const std::vector<int64_t>& matrix(AdjacencyKind kind) const;
  int64_t count(AdjacencyKind kind, int32_t i, int32_t j) const {
    return matrix(kind)[static_cast<size_t>(i) * kNumRoomTypes + j];
  }
};

/// Counts the relations of the knowledge's scans that are in `scans` (all scans when `scans`
/// is empty). Throws Error on a room type that is not a region code.
AdjacencyMatrices adjacencyFromKnowledge(const KnowledgeSet& knowledge,
                                         const std::set<std::string>& scans);

/// Scans of `root`/R2R/R2R_train.json. Throws Error when the file is missing or malformed.
std::set<std::string> trainScans(const std::filesystem::path& root);

/// JSON file: {codes, names, numScans, rooms[30], connected/navigable/visible: 30 rows of 30}.
/// Reading validates sizes, non-negative counts and symmetry and throws Error naming the file
/// and field.
void writeAdjacency(const AdjacencyMatrices& m, const std::filesystem::path& file);
AdjacencyMatrices readAdjacency(const std::filesystem::path& file);

/// Row-normalised matrix: P(neighbour type j | room type i) over (room, neighbour) incidences
/// (a pair of two rooms of the same type counts as two incidences); rows without neighbours
/// are all zero. [30·30] row-major.
std::vector<double> conditionalMatrix(const AdjacencyMatrices& m, AdjacencyKind kind);

}  // namespace winnav::knowledge
