#include "winnav/features/SemanticSensor.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "winnav/core/Error.h"
#include "winnav/core/Parallel.h"
#include "winnav/core/Rng.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/core/ViewGrid.h"
#include "winnav/features/ObjectCategories.h"
#include "winnav/io/CategoryMapping.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/world/House.h"

namespace winnav::features {
namespace {

constexpr double kImageAreaPx = 640.0 * 480.0;

// Oracle observation of one view before noise.
struct ViewObservation {
  std::array<double, kNumRoomTypes> room{};
  std::vector<std::pair<int32_t, float>> objects;  // (mpcat40 index, strength) per sighting
  double depthM = 0;
};

// Per heading: room part and depth; the three rows of a heading share them.
struct HeadingObservation {
  std::array<double, kNumRoomTypes> room{};
  double depthM = 0;
};

void normalise(std::array<double, kNumRoomTypes>& room) {
  double sum = 0;
  for (double v : room) sum += v;
  if (sum > 0) {
    for (double& v : room) v /= sum;
  }
}

// Sightings per view of one viewpoint's BBox file; `category` maps an object to mpcat40.
template <typename CategoryOf>
void addObjects(const std::filesystem::path& file, const CategoryOf& category,
                std::array<ViewObservation, kNumViews>& views) {
  if (!std::filesystem::exists(file)) return;
  const io::ViewpointObjects objects = io::loadBBoxFile(file);
  for (const io::BBoxObject& o : objects.objects) {
    const int32_t cat = category(o, file);
    for (size_t k = 0; k < o.visibleViews.size(); ++k) {
      const std::array<float, 4>& box = o.boxesPx[k];
      const double area = static_cast<double>(box[2]) * static_cast<double>(box[3]) / kImageAreaPx;
      const float strength = static_cast<float>(std::clamp(area, 0.0, 1.0));
      views[static_cast<size_t>(o.visibleViews[k])].objects.emplace_back(cat, strength);
    }
  }
}

// ---- Matterport3D -------------------------------------------------------------------------

std::array<HeadingObservation, kHeadingCount> observeMatterport(const io::ScanConnectivity& scan,
                                                            size_t i,
                                                            const std::vector<int32_t>& roomOf,
                                                            double maxDepthM) {
  const io::ViewpointRecord& here = scan.viewpoints[i];
  const auto p = here.position();
  const double cosHalf = std::cos(kSemanticHalfHfovRad);
  std::array<HeadingObservation, kHeadingCount> out{};
  for (int32_t h = 0; h < kHeadingCount; ++h) {
    const double heading = h * kViewIncrementRad;
    const double dirX = std::sin(heading), dirY = std::cos(heading);
    HeadingObservation& obs = out[static_cast<size_t>(h)];
    if (roomOf[i] >= 0) obs.room[static_cast<size_t>(roomOf[i])] += kCurrentRoomWeight;
    double nearest = maxDepthM;
    for (size_t j = 0; j < scan.viewpoints.size(); ++j) {
      const io::ViewpointRecord& there = scan.viewpoints[j];
      if (j == i || !there.included || !here.visible[j]) continue;
      const auto q = there.position();
      const double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
      const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      if (d > maxDepthM) continue;
      const double horizontal = std::hypot(dx, dy);
      if (horizontal > 0 && (dx * dirX + dy * dirY) / horizontal < cosHalf) continue;
      if (roomOf[j] >= 0) obs.room[static_cast<size_t>(roomOf[j])] += 1.0 / (1.0 + d);
      nearest = std::min(nearest, d);
    }
    normalise(obs.room);
    obs.depthM = nearest;
  }
  return out;
}

// ---- Procedural ---------------------------------------------------------------------------

// Entry distance t >= 0 of the ray p + t·d into `r`, or +inf when it misses.
double rayEntersRect(double px, double py, double dx, double dy, const world::Rect& r) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  const double o[2] = {px, py}, d[2] = {dx, dy}, lo[2] = {r.x0, r.y0}, hi[2] = {r.x1, r.y1};
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < lo[k] || o[k] > hi[k]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (lo[k] - o[k]) / d[k], tb = (hi[k] - o[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0;
}

// The door of `room` on the wall crossed at (x, y) (vertical wall: x fixed), or nullptr.
const world::Door* doorOnWall(const world::House& house, int32_t room, bool verticalWall, double x,
                              double y) {
  constexpr double kTolM = 1e-6;
  for (const world::Door& d : house.doors) {
    if (d.roomA != room && d.roomB != room) continue;
    if (verticalWall != d.vertical()) continue;
    if (verticalWall) {
      if (std::abs(x - d.x0) < 1e-3 && y >= d.y0 - kTolM && y <= d.y1 + kTolM) return &d;
    } else if (std::abs(y - d.y0) < 1e-3 && x >= d.x0 - kTolM && x <= d.x1 + kTolM) {
      return &d;
    }
  }
  return nullptr;
}

HeadingObservation castRay(const world::House& house, int32_t floor, int32_t startRoom, double px,
                           double py, double heading, double maxDepthM) {
  const double dx = std::sin(heading), dy = std::cos(heading);
  const double inf = std::numeric_limits<double>::infinity();
  HeadingObservation obs;
  auto addRoom = [&](int32_t room, double t0, double t1) {
    const int32_t type = roomTypeIndex(house.rooms[static_cast<size_t>(room)].type);
    if (type < 0 || t1 <= t0) return;
    obs.room[static_cast<size_t>(type)] +=
        kRoomDecayM * (std::exp(-t0 / kRoomDecayM) - std::exp(-t1 / kRoomDecayM));
  };
  int32_t room = startRoom;
  double t = 0, wallM = maxDepthM;
  for (size_t guard = 0; guard <= house.rooms.size() + 1; ++guard) {
    const world::Rect& r = house.rooms[static_cast<size_t>(room)].rect;
    const double tx = dx > 1e-12 ? (r.x1 - px) / dx : dx < -1e-12 ? (r.x0 - px) / dx : inf;
    const double ty = dy > 1e-12 ? (r.y1 - py) / dy : dy < -1e-12 ? (r.y0 - py) / dy : inf;
    const double exitM = std::min(tx, ty);
    if (exitM >= maxDepthM) {
      addRoom(room, t, maxDepthM);
      wallM = maxDepthM;
      break;
    }
    addRoom(room, t, exitM);
    wallM = exitM;
    if (!(exitM > t) || std::abs(tx - ty) < 1e-9) break;  // no progress, or a corner: wall
    const double qx = px + exitM * dx, qy = py + exitM * dy;
    const bool verticalWall = tx < ty;
    const world::Door* door =
        doorOnWall(house, room, verticalWall, verticalWall ? (dx > 0 ? r.x1 : r.x0) : qx,
                   verticalWall ? qy : (dy > 0 ? r.y1 : r.y0));
    if (door == nullptr) break;
    const int32_t other = door->roomA == room ? door->roomB : door->roomA;
    if (other < 0) {  // out of the house through an outer door: nothing more to hit
      wallM = maxDepthM;
      break;
    }
    const world::Rect& next = house.rooms[static_cast<size_t>(other)].rect;
    const double ahead = exitM + 1e-6;
    if (!next.contains(px + ahead * dx, py + ahead * dy, -1e-6)) break;
    room = other;
    t = exitM;
  }
  normalise(obs.room);
  double depth = std::min(wallM, maxDepthM);
  for (const world::Object& o : house.objects) {
    if (o.floor != floor || !o.blocksWalking) continue;
    depth = std::min(depth, rayEntersRect(px, py, dx, dy, o.footprint));
  }
  obs.depthM = depth;
  return obs;
}

// ---- Noise and encoding -------------------------------------------------------------------

const std::array<int32_t, kNumRoomTypes>& confusionGroups() {
  static const std::array<int32_t, kNumRoomTypes> groups = [] {
    std::array<int32_t, kNumRoomTypes> g{};
    g.fill(-1);
    const char* members[] = {"a t", "h e s", "l f n v r", "o i m", "k d D B", "p x y", "j u g"};
    for (int32_t k = 0; k < 7; ++k) {
      std::istringstream in(members[k]);
      std::string code;
      while (in >> code) g[static_cast<size_t>(roomTypeIndex(code))] = k;
    }
    return g;
  }();
  return groups;
}

void applyNoise(std::array<ViewObservation, kNumViews>& views, double noise, double maxDepthM,
                Rng& rng) {
  const auto& groups = confusionGroups();
  std::normal_distribution<double> gauss(0.0, 0.3 * noise);
  for (ViewObservation& v : views) {
    if (rng.uniform() < noise) {
      const size_t top =
          static_cast<size_t>(std::max_element(v.room.begin(), v.room.end()) - v.room.begin());
      const int32_t group = v.room[top] > 0 ? groups[top] : -1;
      if (group >= 0) {
        std::vector<size_t> others;
        for (size_t k = 0; k < groups.size(); ++k) {
          if (groups[k] == group && k != top) others.push_back(k);
        }
        const size_t to =
            others[static_cast<size_t>(rng.uniformInt(0, static_cast<int64_t>(others.size()) - 1))];
        v.room[to] += v.room[top];
        v.room[top] = 0;
      }
    }
    std::vector<std::pair<int32_t, float>> kept;
    kept.reserve(v.objects.size() + 1);
    for (const auto& sighting : v.objects) {
      if (!(rng.uniform() < noise)) kept.push_back(sighting);
    }
    if (rng.uniform() < 0.5 * noise) {
      const auto cat = static_cast<int32_t>(rng.uniformInt(1, kNumObjectCategories - 2));
      kept.emplace_back(cat, static_cast<float>(0.005 + 0.045 * rng.uniform()));
    }
    v.objects = std::move(kept);
    v.depthM = std::clamp(v.depthM * (1.0 + gauss(rng.engine())), 0.0, maxDepthM);
  }
}

void encode(const std::array<ViewObservation, kNumViews>& views, double maxDepthM,
            std::vector<float>& values, std::vector<float>& depth) {
  const auto dim = static_cast<size_t>(semanticDim());
  values.assign(kNumViews * dim, 0.f);
  depth.assign(kNumViews, 0.f);
  for (size_t ix = 0; ix < static_cast<size_t>(kNumViews); ++ix) {
    const ViewObservation& v = views[ix];
    float* row = values.data() + ix * dim;
    for (size_t k = 0; k < static_cast<size_t>(kNumRoomTypes); ++k) {
      row[kSemanticRoomOffset + k] = static_cast<float>(v.room[k]);
    }
    for (const auto& [cat, strength] : v.objects) {
      float& slot = row[kSemanticObjectOffset + cat];
      slot = std::max(slot, strength);
    }
    row[kSemanticDepthOffset] = static_cast<float>(v.depthM / maxDepthM);
    row[kSemanticDepthOffset + 1] = static_cast<float>(1.0 / (1.0 + v.depthM));
    depth[ix] = static_cast<float>(v.depthM);
  }
}

void spread(const std::array<HeadingObservation, kHeadingCount>& headings,
            std::array<ViewObservation, kNumViews>& views) {
  for (size_t ix = 0; ix < static_cast<size_t>(kNumViews); ++ix) {
    views[ix].room = headings[ix % kHeadingCount].room;
    views[ix].depthM = headings[ix % kHeadingCount].depthM;
  }
}

}  // namespace

void SemanticConfig::validate() const { validateFields(*this, "semantic sensor config"); }

int32_t semanticDim() { return kNumRoomTypes + kNumObjectCategories + kNumDepthValues; }

int32_t roomConfusionGroup(int32_t roomIndex) {
  if (roomIndex < 0 || roomIndex >= kNumRoomTypes) return -1;
  return confusionGroups()[static_cast<size_t>(roomIndex)];
}

std::unique_ptr<InMemoryStore> buildSemanticFeatures(
    const std::filesystem::path& root, const SemanticConfig& config,
    const std::function<void(int32_t, int32_t)>& progress) {
  config.validate();
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const std::vector<std::string> scans = io::loadScanList(paths.scanList());
  auto houseFile = [&](const std::string& scan) { return root / "houses" / (scan + ".json"); };
  bool anyMatterport = false;
  for (const std::string& scan : scans) anyMatterport |= !std::filesystem::exists(houseFile(scan));

  std::optional<io::RoomLabels> labels;
  std::vector<int32_t> labelToRoom;  // file label index → room-part index
  const ObjectCategories objectCategories(root);
  if (anyMatterport) {
    labels = io::loadRoomLabels(paths.roomLabels());
    for (const std::string& code : labels->codes) {
      labelToRoom.push_back(roomTypeIndex(code));
      WINNAV_CHECK(labelToRoom.back() >= 0, paths.roomLabels().string(), ": label code '", code,
                   "' is not one of the 30 Matterport3D region codes");
    }
  }

  auto store = std::make_unique<InMemoryStore>(semanticDim(), "semantic sensor: " + root.string());
  std::mutex mutex;
  int32_t done = 0;
  const auto total = static_cast<int32_t>(scans.size());
  parallelFor(total, [&](int64_t scanIndex) {
    const std::string& scan = scans[static_cast<size_t>(scanIndex)];
    const io::ScanConnectivity conn = io::loadConnectivity(paths.connectivity(scan));
    Rng rng = Rng::forItem(config.seed, static_cast<uint64_t>(scanIndex));
    const bool procedural = std::filesystem::exists(houseFile(scan));
    std::optional<world::House> house;
    std::vector<int32_t> roomOf(conn.viewpoints.size(), -1);  // room-part index (Matterport3D)
    if (procedural) {
      house = world::readHouse(houseFile(scan));
    } else {
      for (size_t i = 0; i < conn.viewpoints.size(); ++i) {
        const io::RoomLabel* label = labels->find(scan, conn.viewpoints[i].id);
        WINNAV_CHECK(label != nullptr || !conn.viewpoints[i].included, "regions/vp2room_label.json: no label for viewpoint '",
                     conn.viewpoints[i].id, "' of scan '", scan, "'");
        if (label != nullptr && label->labelIndex >= 0 &&
            label->labelIndex < static_cast<int32_t>(labelToRoom.size())) {
          roomOf[i] = labelToRoom[static_cast<size_t>(label->labelIndex)];
        }
      }
    }
    const ScanObjectCategories categories = objectCategories.scan(scan);
    auto categoryOf = [&](const io::BBoxObject& o, const std::filesystem::path& file) {
      return categories.of(o.objId, o.name, file.string());
    };

    std::vector<float> values, depth;
    std::vector<std::pair<std::string, std::pair<std::vector<float>, std::vector<float>>>> results;
    for (size_t i = 0; i < conn.viewpoints.size(); ++i) {
      const io::ViewpointRecord& vp = conn.viewpoints[i];
      if (!vp.included) continue;
      std::array<HeadingObservation, kHeadingCount> headings;
      if (procedural) {
        const auto p = vp.position();
        const auto floor =
            static_cast<int32_t>(std::lround((p[2] - house->cameraHeightM) / house->floorHeightM));
        const int32_t room = house->roomAt(p[0], p[1], floor);
        WINNAV_CHECK(room >= 0, paths.connectivity(scan).string(), ": viewpoint '", vp.id, "' at (",
                     p[0], ", ", p[1], ", ", p[2], ") lies in no room of ",
                     houseFile(scan).string());
        for (int32_t h = 0; h < kHeadingCount; ++h) {
          headings[static_cast<size_t>(h)] =
              castRay(*house, floor, room, p[0], p[1], h * kViewIncrementRad, config.maxDepthM);
        }
      } else {
        headings = observeMatterport(conn, i, roomOf, config.maxDepthM);
      }
      std::array<ViewObservation, kNumViews> views;
      spread(headings, views);
      addObjects(paths.bboxDir() / (scan + "_" + vp.id + ".json"), categoryOf, views);
      if (config.noise > 0) applyNoise(views, config.noise, config.maxDepthM, rng);
      encode(views, config.maxDepthM, values, depth);
      results.emplace_back(featureKey(scan, vp.id), std::make_pair(values, depth));
    }
    const std::lock_guard<std::mutex> lock(mutex);
    for (const auto& [key, entry] : results) store->put(key, entry.first, entry.second);
    ++done;
    if (progress) progress(done, total);
  });
  return store;
}

}  // namespace winnav::features
