#include "CnnViews.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <unordered_map>

#include "winnav/core/Error.h"
#include "winnav/core/Parallel.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/core/ViewGrid.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/Episodes.h"

namespace winnav::train {

int32_t viewRoomClass(const world::House& house, const world::SceneViewpoint& vp,
                      int32_t viewIndex) {
  WINNAV_CHECK(viewIndex >= 0 && viewIndex < 36, "viewRoomClass: view index ", viewIndex,
               " is outside 0..35");
  int32_t room = house.roomAt(vp.x, vp.y, vp.floor);
  if (room < 0) return -1;
  const double heading = viewHeadingRad(viewIndex);
  const double dx = std::sin(heading), dy = std::cos(heading);
  constexpr double kStepM = 0.05, kMaxM = 200.0;
  double px = vp.x, py = vp.y;
  for (double s = kStepM; s < kMaxM; s += kStepM) {
    const double x = vp.x + s * dx, y = vp.y + s * dy;
    if (!world::segmentClear(house, vp.floor, px, py, x, y, false)) break;
    px = x, py = y;
    room = house.roomAt(x, y, vp.floor);
  }
  return roomTypeIndex(house.rooms[room].type);
}

ViewLabels labelViews(const world::House& house, const world::SceneViewpoint& vp,
                      const world::SceneConfig& scene) {
  ViewLabels labels;
  for (int32_t ix = 0; ix < 36; ++ix) {
    // The label depends on the heading only; the three elevations share it.
    labels.roomClass[ix] = ix < 12 ? viewRoomClass(house, vp, ix) : labels.roomClass[ix % 12];
  }
  std::unordered_map<int64_t, int32_t> classOf;
  for (const world::Object& o : house.objects) classOf[o.objId] = mpcat40Index(o.category);
  constexpr double kMinAreaPx = 0.01 * 640 * 480;
  for (const io::BBoxObject& seen : world::objectsSeenFrom(house, vp, scene)) {
    const auto it = classOf.find(seen.objId);
    if (it == classOf.end() || it->second < 0) continue;
    for (size_t k = 0; k < seen.visibleViews.size(); ++k) {
      const auto& box = seen.boxesPx[k];
      if (static_cast<double>(box[2]) * box[3] >= kMinAreaPx) {
        labels.objects[seen.visibleViews[k]][it->second] = 1;
      }
    }
  }
  return labels;
}

namespace cnn {

namespace fs = std::filesystem;

std::vector<std::string> splitScans(const io::DatasetPaths& paths, const std::string& split) {
  std::vector<std::string> scans;
  std::set<std::string> seen;
  for (const io::EpisodeRecord& e : io::loadR2R(paths.episodes(io::Task::kR2R, split))) {
    if (seen.insert(e.scan).second) scans.push_back(e.scan);
  }
  // Keep the scans.txt order so "the first N houses" is well defined.
  const std::vector<std::string> all = io::loadScanList(paths.scanList());
  std::vector<std::string> ordered;
  for (const std::string& s : all) {
    if (seen.count(s)) ordered.push_back(s);
  }
  return ordered;
}

HouseViews loadHouseViews(const io::DatasetPaths& paths, const io::RoomLabels* labels,
                          const std::string& scan) {
  HouseViews hv;
  const fs::path houseFile = paths.root() / "houses" / (scan + ".json");
  WINNAV_CHECK(fs::exists(houseFile), houseFile.string(),
               ": missing (the rendered CNN needs a procedural world)");
  hv.house = world::readHouse(houseFile);
  const io::ScanConnectivity conn = io::loadConnectivity(paths.connectivity(scan));
  for (const io::ViewpointRecord& r : conn.viewpoints) {
    world::SceneViewpoint vp;
    vp.id = r.id;
    const auto p = r.position();
    vp.x = p[0], vp.y = p[1], vp.z = p[2];
    vp.floor = static_cast<int32_t>(
        std::lround((vp.z - hv.house.cameraHeightM) / hv.house.floorHeightM));
    vp.room = hv.house.roomAt(vp.x, vp.y, vp.floor);
    int32_t own = -1;
    if (labels != nullptr) {
      if (const io::RoomLabel* l = labels->find(scan, r.id)) own = roomTypeIndex(l->code);
    }
    hv.viewpoints.push_back(vp);
    hv.ownRoomClass.push_back(own);
  }
  return hv;
}

void packView(const world::ViewImage& view, int32_t w, int32_t h, uint8_t* dst) {
  cv::Mat rgb(view.heightPx, view.widthPx, CV_8UC3, const_cast<uint8_t*>(view.rgb.data()));
  cv::Mat depth(view.heightPx, view.widthPx, CV_32FC1, const_cast<float*>(view.depthM.data()));
  cv::Mat smallRgb, smallDepth;
  cv::resize(rgb, smallRgb, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::resize(depth, smallDepth, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  for (int32_t v = 0; v < h; ++v) {
    const uint8_t* c = smallRgb.ptr<uint8_t>(v);
    const float* d = smallDepth.ptr<float>(v);
    for (int32_t u = 0; u < w; ++u) {
      uint8_t* out = dst + (static_cast<size_t>(v) * w + u) * 4;
      out[0] = c[3 * u], out[1] = c[3 * u + 1], out[2] = c[3 * u + 2];
      const float scaled = std::clamp(d[u] / 10.0f, 0.0f, 1.0f);
      out[3] = static_cast<uint8_t>(std::lround(scaled * 255.0f));
    }
  }
}

float centreMedianDepth(const world::ViewImage& view) {
  std::array<float, 25> values{};
  int n = 0;
  const int32_t cu = view.widthPx / 2, cv0 = view.heightPx / 2;
  for (int32_t dv = -2; dv <= 2; ++dv) {
    for (int32_t du = -2; du <= 2; ++du) {
      const int32_t u = std::clamp(cu + du, 0, view.widthPx - 1);
      const int32_t v = std::clamp(cv0 + dv, 0, view.heightPx - 1);
      values[n++] = view.depthM[static_cast<size_t>(v) * view.widthPx + u];
    }
  }
  std::nth_element(values.begin(), values.begin() + 12, values.end());
  return values[12];
}

ViewSet renderViews(const std::vector<HouseViews>& houses, const std::vector<int32_t>& viewIndices,
                    int32_t width, int32_t height, bool withLabels, int32_t threads,
                    const ProgressFn& progress, const std::string& what) {
  ViewSet set;
  set.width = width, set.height = height;
  int64_t numPanoramas = 0;
  for (const HouseViews& h : houses) numPanoramas += static_cast<int64_t>(h.viewpoints.size());
  const int64_t perPano = static_cast<int64_t>(viewIndices.size());
  set.size = numPanoramas * perPano;
  const size_t viewBytes = static_cast<size_t>(width) * height * 4;
  set.pixels.assign(static_cast<size_t>(set.size) * viewBytes, 0);
  set.room.assign(set.size, -1);
  set.objects.assign(static_cast<size_t>(set.size) * kNumObjectCategories, 0.0f);
  set.panorama.assign(set.size, 0);
  set.panoramaRoom.assign(numPanoramas, -1);
  set.centreDepthM.assign(set.size, 0.0f);
  world::RenderConfig rc;
  rc.widthPx = 2 * width, rc.heightPx = 2 * height, rc.threads = 1;
  int64_t pano = 0;
  for (size_t hi = 0; hi < houses.size(); ++hi) {
    const HouseViews& h = houses[hi];
    const world::Renderer renderer(h.house, rc);
    const int64_t base = pano;
    parallelFor(
        static_cast<int64_t>(h.viewpoints.size()),
        [&](int64_t i) {
          const world::SceneViewpoint& vp = h.viewpoints[i];
          const int64_t p = base + i;
          ViewLabels labels;
          if (withLabels) labels = labelViews(h.house, vp);
          world::ViewImage image;
          for (int64_t k = 0; k < perPano; ++k) {
            const int64_t n = p * perPano + k;
            const int32_t ix = viewIndices[k];
            renderer.renderView(vp.x, vp.y, vp.z, ix, image);
            packView(image, width, height, set.pixels.data() + static_cast<size_t>(n) * viewBytes);
            set.centreDepthM[n] = centreMedianDepth(image);
            set.panorama[n] = p;
            if (withLabels) {
              set.room[n] = labels.roomClass[ix];
              for (int32_t c = 0; c < kNumObjectCategories; ++c) {
                set.objects[static_cast<size_t>(n) * kNumObjectCategories + c] = labels.objects[ix][c];
              }
            }
          }
          set.panoramaRoom[p] = h.ownRoomClass[i];
        },
        threads);
    pano += static_cast<int64_t>(h.viewpoints.size());
    if (progress) {
      progress("rendering " + what + ": house " + std::to_string(hi + 1) + "/" +
               std::to_string(houses.size()));
    }
  }
  return set;
}

std::vector<int32_t> horizonViews(int32_t count) {
  std::vector<int32_t> views;
  for (int32_t k = 0; k < count; ++k) views.push_back(12 + (k * 12) / count);
  return views;
}

torch::Tensor batchInput(const ViewSet& set, const torch::Tensor& index) {
  const torch::Tensor all = torch::from_blob(const_cast<uint8_t*>(set.pixels.data()),
                                             {set.size, set.height, set.width, 4}, torch::kUInt8);
  return all.index_select(0, index).permute({0, 3, 1, 2}).to(torch::kFloat32).div_(255.0f);
}


std::vector<HouseViews> loadSplit(const io::DatasetPaths& paths, const io::RoomLabels& labels,
                                  const std::string& split, int32_t maxHouses) {
  std::vector<std::string> scans = splitScans(paths, split);
  if (maxHouses > 0 && static_cast<int32_t>(scans.size()) > maxHouses) scans.resize(maxHouses);
  std::vector<HouseViews> houses;
  for (const std::string& s : scans) houses.push_back(loadHouseViews(paths, &labels, s));
  return houses;
}

}  // namespace cnn
}  // namespace winnav::train
