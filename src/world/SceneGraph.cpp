#include "winnav/world/SceneGraph.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <queue>

#include "winnav/core/FastHash.h"
#include "winnav/core/ViewGrid.h"
#include "winnav/world/Camera.h"

namespace winnav::world {
namespace {

constexpr double kStepM = 0.05;

bool segmentHitsRect(double ax, double ay, double bx, double by, const Rect& r) {
  // Slab test of the segment a + t (b − a), t in [0, 1], against the rectangle.
  double t0 = 0, t1 = 1;
  const double d[2] = {bx - ax, by - ay}, o[2] = {ax, ay};
  const double lo[2] = {r.x0, r.y0}, hi[2] = {r.x1, r.y1};
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - o[k]) / d[k], tb = (hi[k] - o[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

Rect inflate(const Rect& r, double m) { return {r.x0 - m, r.y0 - m, r.x1 + m, r.y1 + m}; }

// A door joins rooms a and b and contains the wall crossing (x, y) with `margin` to its ends.
bool doorAt(const House& h, int32_t a, int32_t b, double x, double y, double margin) {
  for (const Door& d : h.doors) {
    const bool joins = (d.roomA == a && d.roomB == b) || (d.roomA == b && d.roomB == a);
    if (!joins) continue;
    if (d.vertical()) {
      if (std::abs(x - d.x0) < 2 * kStepM && y >= d.y0 + margin && y <= d.y1 - margin) return true;
    } else if (std::abs(y - d.y0) < 2 * kStepM && x >= d.x0 + margin && x <= d.x1 - margin) {
      return true;
    }
  }
  return false;
}

std::string viewpointId(const std::string& scan, size_t index) {
  const FastStringHash hash;
  uint64_t a = hash(scan + "#" + std::to_string(index) + "#viewpoint-a");
  uint64_t b = hash(scan + "#" + std::to_string(index) + "#viewpoint-b-" + scan);
  a ^= std::hash<std::string>{}(scan) * 0x9E3779B97F4A7C15ull + index;
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%016llx%016llx", static_cast<unsigned long long>(a),
                static_cast<unsigned long long>(b));
  return buffer;
}

bool freeSpot(const House& h, const Room& room, double x, double y, const SceneConfig& c) {
  if (!room.rect.contains(x, y, 0.35)) return false;
  for (const Object& o : h.objects) {
    if (o.room == room.id && o.blocksWalking &&
        inflate(o.footprint, c.furnitureClearanceM).contains(x, y)) {
      return false;
    }
  }
  for (const Stairs& s : h.stairs) {
    if ((s.lowerRoom == room.id || s.upperRoom == room.id) && inflate(s.rect, 0.3).contains(x, y)) {
      return false;
    }
  }
  return true;
}

}  // namespace

bool segmentClear(const House& house, int32_t floor, double ax, double ay, double bx, double by,
                  bool checkFurniture, const SceneConfig& config) {
  const double length = std::hypot(bx - ax, by - ay);
  const int steps = std::max(1, static_cast<int>(std::ceil(length / kStepM)));
  int32_t previous = house.roomAt(ax, ay, floor);
  if (previous < 0) return false;
  double px = ax, py = ay;
  for (int k = 1; k <= steps; ++k) {
    const double t = static_cast<double>(k) / steps;
    const double x = ax + t * (bx - ax), y = ay + t * (by - ay);
    const int32_t room = house.roomAt(x, y, floor);
    if (room < 0) return false;
    if (room != previous &&
        !doorAt(house, previous, room, 0.5 * (px + x), 0.5 * (py + y),
                checkFurniture ? config.doorClearanceM : 0.0)) {
      return false;
    }
    previous = room;
    px = x;
    py = y;
  }
  if (checkFurniture) {
    for (const Object& o : house.objects) {
      if (o.floor == floor && o.blocksWalking &&
          segmentHitsRect(ax, ay, bx, by, inflate(o.footprint, 0.15))) {
        return false;
      }
    }
    for (const Stairs& s : house.stairs) {
      const int32_t lowerFloor = house.rooms[s.lowerRoom].floor;
      if ((floor == lowerFloor || floor == lowerFloor + 1) && segmentHitsRect(ax, ay, bx, by, s.rect)) {
        return false;
      }
    }
  }
  return true;
}

void SceneConfig::validate() const { validateFields(*this, "scene"); }

Scene buildScene(const House& house, const SceneConfig& config) {
  config.validate();
  Scene scene;
  auto add = [&](double x, double y, const Room& room) {
    for (const SceneViewpoint& v : scene.viewpoints) {
      if (v.floor == room.floor && std::hypot(v.x - x, v.y - y) < 0.9) return;
    }
    SceneViewpoint vp;
    vp.x = x;
    vp.y = y;
    vp.z = house.floorZ(room.floor) + house.cameraHeightM;
    vp.room = room.id;
    vp.floor = room.floor;
    scene.viewpoints.push_back(vp);
  };
  // Stairs first: their two viewpoints are joined explicitly below.
  std::vector<std::pair<size_t, size_t>> stairPairs;
  for (const Stairs& s : house.stairs) {
    const Room& lower = house.rooms[s.lowerRoom];
    const Room& upper = house.rooms[s.upperRoom];
    const size_t before = scene.viewpoints.size();
    // At the foot, on the landing; at the top, stepped off the flight towards the room middle.
    const double offY = s.rect.centerY() > upper.rect.centerY() ? s.rect.y0 - 0.7 : s.rect.y1 + 0.7;
    if (freeSpot(house, lower, s.rect.x0 - 0.5, s.rect.centerY(), config) &&
        freeSpot(house, upper, s.rect.x1 - 0.6, offY, config)) {
      add(s.rect.x0 - 0.5, s.rect.centerY(), lower);
      add(s.rect.x1 - 0.6, offY, upper);
    }
    if (scene.viewpoints.size() == before + 2) stairPairs.emplace_back(before, before + 1);
  }
  for (const Door& d : house.doors) {
    if (d.roomB < 0 || d.widthM() < 0.7) continue;
    for (const int32_t r : {d.roomA, d.roomB}) {
      const Room& room = house.rooms[r];
      const double dx = d.vertical() ? (room.rect.centerX() < d.x0 ? -0.6 : 0.6) : 0;
      const double dy = d.vertical() ? 0 : (room.rect.centerY() < d.y0 ? -0.6 : 0.6);
      const double x = d.centerX() + dx, y = d.centerY() + dy;
      if (freeSpot(house, room, x, y, config)) add(x, y, room);
    }
  }
  for (const Room& room : house.rooms) {
    const int nx = std::max(1, static_cast<int>(std::lround(room.rect.width() / config.spacingM)));
    const int ny = std::max(1, static_cast<int>(std::lround(room.rect.depth() / config.spacingM)));
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < ny; ++j) {
        const double x = room.rect.x0 + (i + 0.5) * room.rect.width() / nx;
        const double y = room.rect.y0 + (j + 0.5) * room.rect.depth() / ny;
        if (freeSpot(house, room, x, y, config)) add(x, y, room);
      }
    }
  }
  // Rooms still without a viewpoint: try a finer grid.
  for (const Room& room : house.rooms) {
    const bool has = std::any_of(scene.viewpoints.begin(), scene.viewpoints.end(),
                                 [&](const SceneViewpoint& v) { return v.room == room.id; });
    if (has) continue;
    bool placed = false;
    for (int i = 1; i < 8 && !placed; ++i) {
      for (int j = 1; j < 8 && !placed; ++j) {
        const double x = room.rect.x0 + room.rect.width() * i / 8;
        const double y = room.rect.y0 + room.rect.depth() * j / 8;
        if (freeSpot(house, room, x, y, config)) {
          add(x, y, room);
          placed = std::any_of(scene.viewpoints.begin(), scene.viewpoints.end(),
                               [&](const SceneViewpoint& v) { return v.room == room.id; });
        }
      }
    }
  }

  // Where furniture splits a room or a door approach is tight, the grid leaves islands: add
  // free spots (0.5 m grid) that join two or more components, most joining first.
  auto edge = [&](const SceneViewpoint& a, const SceneViewpoint& b) {
    return a.floor == b.floor && std::hypot(a.x - b.x, a.y - b.y) <= config.maxEdgeM &&
           segmentClear(house, a.floor, a.x, a.y, b.x, b.y, true, config);
  };
  std::vector<std::vector<uint8_t>> walk;
  auto rebuildEdges = [&] {
    const size_t n = scene.viewpoints.size();
    walk.assign(n, std::vector<uint8_t>(n, 0));
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = i + 1; j < n; ++j) walk[i][j] = walk[j][i] = edge(scene.viewpoints[i], scene.viewpoints[j]);
    }
    for (const auto& [i, j] : stairPairs) walk[i][j] = walk[j][i] = 1;
  };
  auto components = [&](std::vector<int32_t>& comp) {
    const size_t n = scene.viewpoints.size();
    comp.assign(n, -1);
    int32_t count = 0;
    for (size_t s0 = 0; s0 < n; ++s0) {
      if (comp[s0] >= 0) continue;
      std::queue<size_t> queue;
      queue.push(s0);
      comp[s0] = count;
      while (!queue.empty()) {
        const size_t u = queue.front();
        queue.pop();
        for (size_t v = 0; v < n; ++v) {
          if (comp[v] < 0 && walk[u][v]) {
            comp[v] = count;
            queue.push(v);
          }
        }
      }
      ++count;
    }
    return count;
  };
  rebuildEdges();
  std::vector<int32_t> comp;
  for (int round = 0; round < 60 && components(comp) > 1; ++round) {
    double bestX = 0, bestY = 0;
    const Room* bestRoom = nullptr;
    size_t bestJoined = 1;
    for (const Room& room : house.rooms) {
      for (double x = room.rect.x0 + 0.4; x < room.rect.x1 - 0.35; x += 0.5) {
        for (double y = room.rect.y0 + 0.4; y < room.rect.y1 - 0.35; y += 0.5) {
          if (!freeSpot(house, room, x, y, config)) continue;
          SceneViewpoint probe;
          probe.x = x, probe.y = y, probe.floor = room.floor;
          std::vector<int32_t> joined;
          for (size_t i = 0; i < scene.viewpoints.size(); ++i) {
            if (std::find(joined.begin(), joined.end(), comp[i]) == joined.end() &&
                edge(probe, scene.viewpoints[i])) {
              joined.push_back(comp[i]);
            }
          }
          if (joined.size() > bestJoined) {
            bestJoined = joined.size();
            bestX = x, bestY = y, bestRoom = &room;
          }
        }
      }
    }
    if (bestRoom == nullptr) break;
    SceneViewpoint vp;
    vp.x = bestX, vp.y = bestY, vp.z = house.floorZ(bestRoom->floor) + house.cameraHeightM;
    vp.room = bestRoom->id, vp.floor = bestRoom->floor;
    scene.viewpoints.push_back(vp);
    rebuildEdges();
  }

  // Whatever furniture still boxes in: keep the largest component only; a room left without
  // viewpoints is reported (the world generator then draws another house).
  const int32_t numComponents = components(comp);
  if (numComponents > 1) {
    std::vector<size_t> sizes(static_cast<size_t>(numComponents), 0);
    for (const int32_t c : comp) ++sizes[c];
    const int32_t keep = static_cast<int32_t>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
    std::vector<SceneViewpoint> kept;
    for (size_t i = 0; i < scene.viewpoints.size(); ++i) {
      if (comp[i] == keep) kept.push_back(scene.viewpoints[i]);
    }
    std::vector<std::pair<size_t, size_t>> keptStairs;
    for (const auto& [i, j] : stairPairs) {
      if (comp[i] != keep) continue;
      auto index = [&](size_t old) {
        size_t k = 0;
        for (size_t t = 0; t < old; ++t) k += comp[t] == keep;
        return k;
      };
      keptStairs.emplace_back(index(i), index(j));
    }
    scene.viewpoints = std::move(kept);
    stairPairs = std::move(keptStairs);
    rebuildEdges();
  }
  scene.roomsWithoutViewpoint.clear();
  for (const Room& room : house.rooms) {
    if (std::none_of(scene.viewpoints.begin(), scene.viewpoints.end(),
                     [&](const SceneViewpoint& v) { return v.room == room.id; })) {
      scene.roomsWithoutViewpoint.push_back(room.id);
    }
  }

  const size_t n = scene.viewpoints.size();
  scene.connectivity.scan = house.scan;
  scene.connectivity.viewpoints.resize(n);
  for (size_t i = 0; i < n; ++i) {
    SceneViewpoint& v = scene.viewpoints[i];
    v.id = viewpointId(house.scan, i);
    io::ViewpointRecord& rec = scene.connectivity.viewpoints[i];
    rec.id = v.id;
    rec.pose = {1, 0, 0, v.x, 0, 1, 0, v.y, 0, 0, 1, v.z, 0, 0, 0, 1};
    rec.included = true;
    rec.heightM = house.cameraHeightM;
    rec.visible.assign(n, 0);
    rec.unobstructed = walk[i];
  }
  for (size_t i = 0; i < n; ++i) {
    const SceneViewpoint& a = scene.viewpoints[i];
    for (size_t j = i + 1; j < n; ++j) {
      const SceneViewpoint& b = scene.viewpoints[j];
      const bool sees = walk[i][j] || (a.floor == b.floor &&
                                       segmentClear(house, a.floor, a.x, a.y, b.x, b.y, false, config));
      scene.connectivity.viewpoints[i].visible[j] = scene.connectivity.viewpoints[j].visible[i] = sees;
    }
  }
  scene.connected = n > 0 && components(comp) == 1;
  return scene;
}

std::vector<io::BBoxObject> objectsSeenFrom(const House& house, const SceneViewpoint& vp,
                                            const SceneConfig& config) {
  std::vector<io::BBoxObject> seen;
  ViewCamera camera;
  camera.widthPx = 640;
  camera.heightPx = 480;
  const double floorZ = house.floorZ(vp.floor);
  for (const Object& o : house.objects) {
    if (o.floor != vp.floor) continue;
    const double cx = o.footprint.centerX(), cy = o.footprint.centerY();
    if (std::hypot(cx - vp.x, cy - vp.y) > config.objectRangeM) continue;
    // Look at a point just in front of the object's face, so wall-mounted things count.
    const double tx = cx + 0.1 * (vp.x - cx), ty = cy + 0.1 * (vp.y - cy);
    if (!segmentClear(house, vp.floor, vp.x, vp.y, tx, ty, false, config)) continue;
    io::BBoxObject bbox;
    bbox.objId = o.objId;
    bbox.name = o.name;
    for (int32_t ix = 0; ix < kNumViews; ++ix) {
      const double heading = viewHeadingRad(ix);
      const double elevation = viewElevationRad(ix);
      double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
      int front = 0;
      for (int c = 0; c < 8; ++c) {
        const std::array<double, 3> corner{(c & 1 ? o.footprint.x1 : o.footprint.x0) - vp.x,
                                           (c & 2 ? o.footprint.y1 : o.footprint.y0) - vp.y,
                                           floorZ + (c & 4 ? o.z1 : o.z0) - vp.z};
        double u = 0, v = 0, depth = 0;
        if (!camera.project(heading, elevation, corner, u, v, depth)) continue;
        ++front;
        u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
      }
      if (front < 4) continue;  // mostly behind the camera
      u0 = std::max(u0, 0.0), v0 = std::max(v0, 0.0);
      u1 = std::min(u1, 640.0), v1 = std::min(v1, 480.0);
      if (u1 - u0 < 2 || v1 - v0 < 2) continue;
      bbox.visibleViews.push_back(static_cast<int8_t>(ix));
      bbox.boxesPx.push_back({static_cast<float>(std::floor(u0)), static_cast<float>(std::floor(v0)),
                              static_cast<float>(std::round(u1 - u0)),
                              static_cast<float>(std::round(v1 - v0))});
    }
    if (!bbox.visibleViews.empty()) seen.push_back(std::move(bbox));
  }
  return seen;
}

}  // namespace winnav::world
