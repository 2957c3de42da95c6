#pragma once
/// Room-type statistics of real homes that the house generator is calibrated on: how many
/// rooms of each type the Matterport3D train scans hold, and how often two room types are
/// adjacent (a navigable edge joins viewpoints of two different rooms; each room pair counts
/// once). Statistics only — no data — so the result is committed as an asset and embedded.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>

namespace winnav::world {

struct RoomStatistics {
  int32_t numHouses = 0;
  std::map<std::string, int64_t> roomCounts;  ///< region code → rooms
  /// (code a, code b) with a <= b → adjacent room pairs.
  std::map<std::pair<std::string, std::string>, int64_t> adjacencyCounts;

  /// Adjacency count of an unordered pair (0 when absent).
  int64_t adjacency(const std::string& a, const std::string& b) const;
};

/// Computes the statistics over the scans of `<root>/R2R/R2R_train.json`, using the room
/// labels of `<root>/regions/vp2room_label.json` (viewpoints with region_index −1 belong to no
/// room and are skipped).
RoomStatistics computeRoomStatistics(const std::filesystem::path& mp3dRoot);

/// JSON I/O. read throws Error naming file and field.
void writeRoomStatistics(const RoomStatistics& stats, const std::filesystem::path& file);
RoomStatistics parseRoomStatistics(const std::string& jsonText, const std::string& label);

/// The committed asset (assets/world/mp3d_calibration.json), compiled into the library.
const RoomStatistics& matterportCalibration();

/// Jensen–Shannon divergence (base 2, in [0, 1]) between the adjacency distributions over type
/// pairs of two statistics.
double adjacencyJsDivergence(const RoomStatistics& a, const RoomStatistics& b);

}  // namespace winnav::world
