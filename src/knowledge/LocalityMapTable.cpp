#include "winnav/knowledge/LocalityMapTable.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>

#include "winnav/core/Angles.h"
#include "winnav/core/Error.h"
#include "winnav/core/Parallel.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/world/House.h"

namespace winnav::knowledge {
namespace {

constexpr char kMagic[4] = {'W', 'N', 'L', 'M'};
constexpr uint32_t kVersion = 1;

template <typename T>
void put(std::ofstream& out, const T& v) {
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
      std::vector<LabelledPoint> points;
      for (const auto& vp : conn.viewpoints) {
        if (!vp.included) continue;
        const io::RoomLabel* l = labels->find(scan, vp.id);
        const int8_t type = l != nullptr && l->regionIndex >= 0 ? roomTypeIndex(l->code) : kCellUnknown;
        points.push_back({vp.pose[3], vp.pose[7], vp.pose[11], type});
      }
      for (const auto& vp : conn.viewpoints) {
        if (!vp.included) continue;
        std::vector<int8_t> all;
        for (int32_t h = 0; h < kNumHeadings; ++h) {
          const auto m = localityMapFromLabels(points, vp.pose[3], vp.pose[7], vp.pose[11], h * kPi / 6, config);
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

const int8_t* LocalityMapTable::map(const std::string& key, int32_t headingIndex) const {
  const auto it = index_.find(key);
  WINNAV_CHECK(it != index_.end(), "locality maps: no viewpoint '", key, "'");
  WINNAV_CHECK(headingIndex >= 0 && headingIndex < kNumHeadings, "locality maps: heading index must be 0..11, got ",
               headingIndex);
  const size_t per = static_cast<size_t>(config_.grid) * config_.grid;
  return cells_.data() + (it->second * kNumHeadings + static_cast<size_t>(headingIndex)) * per;
}

void LocalityMapTable::save(const std::filesystem::path& file) const {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    WINNAV_CHECK(out.good(), file.string(), ": cannot open for writing");
    out.write(kMagic, 4);
    put(out, kVersion);
    put(out, config_.grid);
    put(out, config_.cellM);
    put(out, config_.labelRadiusM);
    put(out, static_cast<uint32_t>(keys_.size()));
    for (const auto& k : keys_) {
      put(out, static_cast<uint16_t>(k.size()));
      out.write(k.data(), static_cast<std::streamsize>(k.size()));
    }
    out.write(reinterpret_cast<const char*>(cells_.data()), static_cast<std::streamsize>(cells_.size()));
    WINNAV_CHECK(out.good(), file.string(), ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  WINNAV_CHECK(!ec, file.string(), ": cannot move the finished file into place");
}

LocalityMapTable LocalityMapTable::load(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  WINNAV_CHECK(in.good(), file, ": cannot open file");
  char magic[4] = {};
  in.read(magic, 4);
  WINNAV_CHECK(in.good() && std::memcmp(magic, kMagic, 4) == 0, file, ": not a winnav locality map file");
  const auto version = get<uint32_t>(in, file, "the version");
  WINNAV_CHECK(version == kVersion, file, ": version ", version, " (this build reads ", kVersion, ")");
  LocalityMapTable t;
  t.config_.grid = get<int32_t>(in, file, "the grid size");
  t.config_.cellM = get<double>(in, file, "the cell size");
  t.config_.labelRadiusM = get<double>(in, file, "the label radius");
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
    WINNAV_CHECK(c >= kCellUnknown && c < 30, file, ": cell value ", static_cast<int>(c), " out of range");
  }
  return t;
}

void drawLocalityMap(const std::vector<int8_t>& cells, const LocalityMapConfig& config, const std::string& title,
                     const std::filesystem::path& png, const std::filesystem::path& planPng) {
  const int32_t g = config.grid;
  WINNAV_CHECK(cells.size() == static_cast<size_t>(g) * g, "locality map: expected ", g * g, " cells, got ",
               cells.size());
  const int cell = std::max(24, 360 / g);
  const int gridPx = cell * g;
  const int legendW = 220, top = 40;
  cv::Mat img(top + gridPx + 30, gridPx + legendW + 40, CV_8UC3, cv::Scalar(250, 250, 248));
  auto colourOf = [](int8_t t) {
    if (t == kCellNone) return cv::Scalar(60, 60, 60);
    if (t == kCellUnknown) return cv::Scalar(205, 205, 205);
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((t * 37) % 180, 140 + (t % 3) * 40, 230)), bgr;
    cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
    const auto v = bgr.at<cv::Vec3b>(0, 0);
    return cv::Scalar(v[0], v[1], v[2]);
  };
  static const char* kCodes = "abcdefghijklmnoprstuvwxyzBCDSZ";
  cv::putText(img, title, {10, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  std::vector<int8_t> present;
  for (int32_t r = 0; r < g; ++r) {
    for (int32_t c = 0; c < g; ++c) {
      const int8_t t = cells[static_cast<size_t>(r) * g + c];
      const cv::Rect box(20 + c * cell, top + r * cell, cell, cell);
      cv::rectangle(img, box, colourOf(t), cv::FILLED);
      cv::rectangle(img, box, cv::Scalar(255, 255, 255), 1);
      if (std::find(present.begin(), present.end(), t) == present.end()) present.push_back(t);
    }
  }
  // The agent: a triangle pointing up in the centre cell.
  const cv::Point centre(20 + (g / 2) * cell + cell / 2, top + (g / 2) * cell + cell / 2);
  std::vector<cv::Point> arrow{{centre.x, centre.y - cell / 3}, {centre.x - cell / 4, centre.y + cell / 4},
                               {centre.x + cell / 4, centre.y + cell / 4}};
  cv::fillConvexPoly(img, arrow, cv::Scalar(20, 20, 200), cv::LINE_AA);
  std::sort(present.begin(), present.end());
  int y = top + 10;
  for (const int8_t t : present) {
    cv::rectangle(img, cv::Rect(gridPx + 40, y, 16, 16), colourOf(t), cv::FILLED);
    const std::string name = t == kCellNone ? "none (wall/outside)" : t == kCellUnknown ? "unknown"
                                                                                          : world::roomTypeName(std::string(1, kCodes[t]));
    cv::putText(img, name, {gridPx + 62, y + 13}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    y += 24;
  }
  cv::putText(img, "agent at the centre, facing up; cell " + std::to_string(config.cellM).substr(0, 4) + " m",
              {10, top + gridPx + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  cv::Mat out = img;
  if (!planPng.empty()) {
    cv::Mat plan = cv::imread(planPng.string(), cv::IMREAD_COLOR);
    WINNAV_CHECK(!plan.empty(), planPng.string(), ": cannot read the plan image");
    const int h = std::max(plan.rows, img.rows);
    cv::Mat left(h, plan.cols, CV_8UC3, cv::Scalar(250, 250, 248)), right(h, img.cols, CV_8UC3, cv::Scalar(250, 250, 248));
    plan.copyTo(left(cv::Rect(0, 0, plan.cols, plan.rows)));
    img.copyTo(right(cv::Rect(0, 0, img.cols, img.rows)));
    cv::hconcat(left, right, out);
  }
  WINNAV_CHECK(cv::imwrite(png.string(), out), png.string(), ": cannot write PNG");
}

}  // namespace winnav::knowledge
