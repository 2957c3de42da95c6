#include "winnav/knowledge/LocalityMapTable.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include "winnav/core/Angles.h"
#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/core/Parallel.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/knowledge/RoomExtents.h"
#include "winnav/world/Augment.h"
#include "winnav/world/House.h"

namespace winnav::knowledge {
namespace {

constexpr char kMagic[4] = {'W', 'N', 'L', 'M'};
constexpr uint32_t kVersion = 2;  // 2 added the label rule; version 1 files were all "nearest"

template <typename T>
void put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <typename T>
T get(std::ifstream& in, const std::string& file, const char* what) {
  T v{};
  in.read(reinterpret_cast<char*>(&v), sizeof v);
  WINNAV_CHECK(in.good(), file, ": truncated while reading ", what);
  return v;
}

}  // namespace

ScanObjects loadScanObjects(const io::DatasetPaths& paths, const std::vector<std::string>& scans) {
  ScanObjects out;
  std::error_code ec;
  if (!std::filesystem::is_directory(paths.bboxDir(), ec) || !std::filesystem::exists(paths.objectPositions(), ec)) {
    return out;
  }
  for (io::ViewpointObjects& v : io::loadBBoxDir(paths.bboxDir(), scans)) out.byScan[v.scan].push_back(std::move(v));
  out.positions = io::loadObjectPositions(paths.objectPositions());
  return out;
}

LabelledScan::LabelledScan(const io::ScanConnectivity& conn, const io::RoomLabels& labels, const ScanObjects& objects,
                           const LocalityMapConfig& config)
    : config_(config) {
  config_.validate();
  std::vector<bool> labelled;
  for (const auto& vp : conn.viewpoints) {
    const io::RoomLabel* l = labels.find(conn.scan, vp.id);
    const int8_t type = l != nullptr && l->regionIndex >= 0 ? cellOfRoomCode(l->code) : kCellUnknown;
    labelled.push_back(vp.included && type >= 0);
    if (vp.included) viewpoints_.push_back({vp.pose[3], vp.pose[7], vp.pose[11], type});
  }
  if (config_.labels == LabelRule::kExtent && std::find(labelled.begin(), labelled.end(), true) != labelled.end()) {
    const auto seen = objects.byScan.find(conn.scan);
    rooms_ = roomExtents(world::describeMatterportScan(
                             conn, labels, seen != objects.byScan.end() ? seen->second : std::vector<io::ViewpointObjects>{},
                             objects.positions, nullptr),
                         labelled);
  }
}

std::vector<int8_t> LabelledScan::map(double x, double y, double z, double headingRad) const {
  return config_.labels == LabelRule::kExtent ? localityMapFromExtents(rooms_, viewpoints_, x, y, z, headingRad, config_)
                                              : localityMapFromLabels(viewpoints_, x, y, z, headingRad, config_);
}

void LocalityMapTable::add(const std::string& key, const std::vector<int8_t>& cells12) {
  index_.emplace(key, keys_.size());
  keys_.push_back(key);
  cells_.insert(cells_.end(), cells12.begin(), cells12.end());
}

LocalityMapTable LocalityMapTable::build(const std::filesystem::path& root, const LocalityMapConfig& config,
                                         const std::function<void(int32_t, int32_t)>& progress,
                                         const std::vector<std::string>& only) {
  config.validate();
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const auto scans = only.empty() ? io::loadScanList(paths.scanList()) : only;
  std::unique_ptr<io::RoomLabels> labels;
  std::error_code ec;
  struct ScanMaps {
    std::vector<std::string> keys;
    std::vector<std::vector<int8_t>> cells;
  };
  std::vector<ScanMaps> perScan(scans.size());
  bool needLabels = false;
  for (const auto& s : scans) needLabels = needLabels || !std::filesystem::exists(root / "houses" / (s + ".json"), ec);
  if (needLabels) labels = std::make_unique<io::RoomLabels>(io::loadRoomLabels(paths.roomLabels()));
  const ScanObjects objects = needLabels && config.labels == LabelRule::kExtent ? loadScanObjects(paths, scans)
                                                                                : ScanObjects{};
  std::mutex mutex;
  int32_t done = 0;
  parallelFor(static_cast<int64_t>(scans.size()), [&](int64_t i) {
    const std::string& scan = scans[static_cast<size_t>(i)];
    const io::ScanConnectivity conn = io::loadConnectivity(paths.connectivity(scan));
    const std::filesystem::path houseFile = root / "houses" / (scan + ".json");
    ScanMaps& out = perScan[static_cast<size_t>(i)];
    std::error_code e;
    if (std::filesystem::exists(houseFile, e)) {
      const world::House house = world::readHouse(houseFile);
      for (const auto& vp : conn.viewpoints) {
        if (!vp.included) continue;
        const int32_t floor = static_cast<int32_t>(std::floor(vp.pose[11] / house.floorHeightM));
        std::vector<int8_t> all;
        for (int32_t h = 0; h < kNumHeadings; ++h) {
          const auto m = localityMapFromPlan(house, floor, vp.pose[3], vp.pose[7], h * kPi / 6, config);
          all.insert(all.end(), m.begin(), m.end());
        }
        out.keys.push_back(scan + "_" + vp.id);
        out.cells.push_back(std::move(all));
      }
    } else {
      const LabelledScan labelled(conn, *labels, objects, config);
      for (const auto& vp : conn.viewpoints) {
        if (!vp.included) continue;
        std::vector<int8_t> all;
        for (int32_t h = 0; h < kNumHeadings; ++h) {
          const auto m = labelled.map(vp.pose[3], vp.pose[7], vp.pose[11], h * kPi / 6);
          all.insert(all.end(), m.begin(), m.end());
        }
        out.keys.push_back(scan + "_" + vp.id);
        out.cells.push_back(std::move(all));
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    ++done;
    if (progress) progress(done, static_cast<int32_t>(scans.size()));
  });
  LocalityMapTable table;
  table.config_ = config;
  for (const ScanMaps& s : perScan) {
    for (size_t k = 0; k < s.keys.size(); ++k) table.add(s.keys[k], s.cells[k]);
  }
  return table;
}

std::vector<double> LocalityMapTable::knownByRing() const {
  const int32_t g = config_.grid, half = g / 2;
  std::vector<int64_t> known(static_cast<size_t>(half) + 1, 0), all(static_cast<size_t>(half) + 1, 0);
  for (size_t i = 0; i < cells_.size(); ++i) {
    const auto cell = static_cast<int32_t>(i % (static_cast<size_t>(g) * g));
    const auto ring = static_cast<size_t>(cellRing(cell, g));
    ++all[ring];
    if (cells_[i] != kCellUnknown) ++known[ring];
  }
  std::vector<double> out(all.size(), 0.0);
  for (size_t k = 0; k < out.size(); ++k) out[k] = all[k] > 0 ? static_cast<double>(known[k]) / static_cast<double>(all[k]) : 0.0;
  return out;
}

const int8_t* LocalityMapTable::map(const std::string& key, int32_t headingIndex) const {
  const auto it = index_.find(key);
  WINNAV_CHECK(it != index_.end(), "locality maps: no viewpoint '", key, "'");
  WINNAV_CHECK(headingIndex >= 0 && headingIndex < kNumHeadings, "locality maps: heading index must be 0..11, got ",
               headingIndex);
  const size_t per = static_cast<size_t>(config_.grid) * config_.grid;
  return cells_.data() + (it->second * kNumHeadings + static_cast<size_t>(headingIndex)) * per;
}

void LocalityMapTable::save(const std::filesystem::path& file) const {
  std::ostringstream out;
  out.write(kMagic, 4);
  put(out, kVersion);
  put(out, config_.grid);
  put(out, config_.cellM);
  put(out, config_.labelRadiusM);
  put(out, static_cast<uint8_t>(config_.labels));
  put(out, static_cast<uint32_t>(keys_.size()));
  for (const auto& k : keys_) {
    put(out, static_cast<uint16_t>(k.size()));
    out.write(k.data(), static_cast<std::streamsize>(k.size()));
  }
  out.write(reinterpret_cast<const char*>(cells_.data()), static_cast<std::streamsize>(cells_.size()));
  writeFileAtomically(file, out.str());
}

LocalityMapTable LocalityMapTable::load(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  WINNAV_CHECK(in.good(), file, ": cannot open file");
  char magic[4] = {};
  in.read(magic, 4);
  WINNAV_CHECK(in.good() && std::memcmp(magic, kMagic, 4) == 0, file, ": not a winnav locality map file");
  const auto version = get<uint32_t>(in, file, "the version");
  WINNAV_CHECK(version == 1 || version == kVersion, file, ": version ", version, " (this build reads 1 to ", kVersion,
               ")");
  LocalityMapTable t;
  t.config_.grid = get<int32_t>(in, file, "the grid size");
  t.config_.cellM = get<double>(in, file, "the cell size");
  t.config_.labelRadiusM = get<double>(in, file, "the label radius");
  if (version >= 2) {
    const auto rule = get<uint8_t>(in, file, "the label rule");
    WINNAV_CHECK(rule <= static_cast<uint8_t>(LabelRule::kExtent), file, ": label rule ", static_cast<int>(rule),
                 " (0 nearest, 1 extent)");
    t.config_.labels = static_cast<LabelRule>(rule);
  }
  try {
    t.config_.validate();
  } catch (const Error& e) {
    fail(file, ": ", e.what());
  }
  const auto n = get<uint32_t>(in, file, "the key count");
  WINNAV_CHECK(n <= 10'000'000, file, ": implausible key count ", n);
  for (uint32_t i = 0; i < n; ++i) {
    const auto len = get<uint16_t>(in, file, "a key length");
    std::string key(len, '\0');
    in.read(key.data(), len);
    WINNAV_CHECK(in.good(), file, ": truncated in key ", i);
    t.index_.emplace(key, t.keys_.size());
    t.keys_.push_back(std::move(key));
  }
  const size_t cells = static_cast<size_t>(n) * kNumHeadings * t.config_.grid * t.config_.grid;
  t.cells_.resize(cells);
  in.read(reinterpret_cast<char*>(t.cells_.data()), static_cast<std::streamsize>(cells));
  WINNAV_CHECK(static_cast<size_t>(in.gcount()) == cells, file, ": truncated: ", in.gcount(), " of ", cells,
               " cell bytes");
  for (const int8_t c : t.cells_) {
    WINNAV_CHECK(c >= kCellUnknown && c < kNumRoomTypes, file, ": cell value ", static_cast<int>(c), " out of range");
  }
  return t;
}

}  // namespace winnav::knowledge
