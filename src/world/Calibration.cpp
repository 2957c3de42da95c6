#include "winnav/world/Calibration.h"

#include <cmath>
#include <fstream>
#include <set>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/graph/NavGraph.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/JsonReader.h"
#include "winnav/io/RoomLabels.h"

namespace winnav::world {

extern const char* const kMatterportCalibrationJson;  // generated from the asset by CMake

int64_t RoomStatistics::adjacency(const std::string& a, const std::string& b) const {
  const auto it = adjacencyCounts.find(a <= b ? std::make_pair(a, b) : std::make_pair(b, a));
  return it == adjacencyCounts.end() ? 0 : it->second;
}

RoomStatistics computeRoomStatistics(const std::filesystem::path& mp3dRoot) {
  const io::DatasetPaths paths = io::DatasetPaths::open(mp3dRoot);
  const auto episodes = io::loadR2R(paths.episodes(io::Task::kR2R, "train"));
  std::set<std::string> scans;
  for (const auto& e : episodes) scans.insert(e.scan);
  const io::RoomLabels labels = io::loadRoomLabels(paths.roomLabels());
  RoomStatistics stats;
  stats.numHouses = static_cast<int32_t>(scans.size());
  for (const std::string& scan : scans) {
    const io::ScanConnectivity conn = io::loadConnectivity(paths.connectivity(scan));
    std::vector<const io::RoomLabel*> room(conn.viewpoints.size(), nullptr);
    std::set<std::pair<int32_t, std::string>> rooms;
    for (size_t i = 0; i < conn.viewpoints.size(); ++i) {
      if (!conn.viewpoints[i].included) continue;
      const io::RoomLabel* label = labels.find(scan, conn.viewpoints[i].id);
      WINNAV_CHECK(label != nullptr, paths.roomLabels().string(), ": no label for viewpoint '",
                   conn.viewpoints[i].id, "' of scan '", scan, "'");
      if (label->regionIndex < 0) continue;
      room[i] = label;
      rooms.emplace(label->regionIndex, label->code);
    }
    for (const auto& r : rooms) ++stats.roomCounts[r.second];
    std::set<std::pair<int32_t, int32_t>> pairs;
    for (size_t i = 0; i < conn.viewpoints.size(); ++i) {
      if (room[i] == nullptr) continue;
      for (size_t j = i + 1; j < conn.viewpoints.size(); ++j) {
        if (room[j] == nullptr || !conn.viewpoints[i].unobstructed[j]) continue;
        const int32_t a = room[i]->regionIndex, b = room[j]->regionIndex;
        if (a == b || !pairs.emplace(std::min(a, b), std::max(a, b)).second) continue;
        const std::string& ta = room[i]->code;
        const std::string& tb = room[j]->code;
        ++stats.adjacencyCounts[ta <= tb ? std::make_pair(ta, tb) : std::make_pair(tb, ta)];
      }
    }
  }
  return stats;
}

void writeRoomStatistics(const RoomStatistics& stats, const std::filesystem::path& file) {
  io::Json rooms = io::Json::object(), pairs = io::Json::array();
  for (const auto& [code, n] : stats.roomCounts) rooms[code] = n;
  for (const auto& [key, n] : stats.adjacencyCounts) pairs.push_back({key.first, key.second, n});
  const io::Json doc = {
      {"description",
       "Room-type statistics of the Matterport3D train scans (R2R train): rooms per region "
       "code and adjacent room pairs per code pair (a navigable edge joins two rooms). "
       "Recompute with: winnav world calibrate --data ../shared/data/mp3d"},
      {"numHouses", stats.numHouses},
      {"roomCounts", rooms},
      {"adjacency", pairs}};
  writeFileAtomically(file, doc.dump(1) + '\n');
}

RoomStatistics parseRoomStatistics(const std::string& jsonText, const std::string& label) {
  const io::Json doc = io::parseJson(jsonText, label);
  const io::JsonWhere where(label);
  RoomStatistics stats;
  stats.numHouses = static_cast<int32_t>(io::asInt(io::requireField(doc, "numHouses", where), where.field("numHouses")));
  const io::JsonWhere roomsAt = where.field("roomCounts");
  const io::Json& rooms = io::asObject(io::requireField(doc, "roomCounts", where), roomsAt);
  for (auto it = rooms.begin(); it != rooms.end(); ++it) {
    stats.roomCounts[it.key()] = io::asInt(it.value(), roomsAt.key(it.key()));
  }
  const io::JsonWhere adjAt = where.field("adjacency");
  const io::Json& adj = io::asArray(io::requireField(doc, "adjacency", where), adjAt);
  for (size_t i = 0; i < adj.size(); ++i) {
    const io::Json& row = io::asArray(adj[i], adjAt.element(i), 3);
    std::string a = io::asString(row[0], adjAt.element(i).element(0));
    std::string b = io::asString(row[1], adjAt.element(i).element(1));
    if (b < a) std::swap(a, b);
    stats.adjacencyCounts[{a, b}] = io::asInt(row[2], adjAt.element(i).element(2));
  }
  return stats;
}

const RoomStatistics& matterportCalibration() {
  static const RoomStatistics stats =
      parseRoomStatistics(kMatterportCalibrationJson, "assets/world/mp3d_calibration.json");
  return stats;
}

double adjacencyJsDivergence(const RoomStatistics& a, const RoomStatistics& b) {
  std::set<std::pair<std::string, std::string>> keys;
  double na = 0, nb = 0;
  for (const auto& [k, n] : a.adjacencyCounts) keys.insert(k), na += static_cast<double>(n);
  for (const auto& [k, n] : b.adjacencyCounts) keys.insert(k), nb += static_cast<double>(n);
  if (na == 0 || nb == 0) return 1.0;
  double js = 0;
  for (const auto& k : keys) {
    const auto ia = a.adjacencyCounts.find(k);
    const auto ib = b.adjacencyCounts.find(k);
    const double p = ia == a.adjacencyCounts.end() ? 0 : static_cast<double>(ia->second) / na;
    const double q = ib == b.adjacencyCounts.end() ? 0 : static_cast<double>(ib->second) / nb;
    const double m = 0.5 * (p + q);
    if (p > 0) js += 0.5 * p * std::log2(p / m);
    if (q > 0) js += 0.5 * q * std::log2(q / m);
  }
  return js;
}

}  // namespace winnav::world
