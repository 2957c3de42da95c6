#include "winnav/knowledge/LocalityMap.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "winnav/core/Error.h"
#include "winnav/knowledge/RoomExtents.h"
#include "winnav/world/Augment.h"

namespace winnav::knowledge {

void LocalityMapConfig::validate() const {
  validateFields(*this, "locality map");
  WINNAV_CHECK(grid % 2 == 1, "locality map: grid must be odd (the agent needs a centre cell), got ", grid);
}

int8_t cellOfRoomCode(const std::string& code) {
  const int32_t type = winnav::roomTypeIndex(code);
  return type == kNoRoomType ? kCellUnknown : static_cast<int8_t>(type);
}

int8_t instructedRoomType(const std::string& instruction) {
  static const std::vector<std::pair<std::string, std::string>> names = [] {
    std::vector<std::pair<std::string, std::string>> v;
    for (const std::string& c : roomTypeCodes()) {
      if (c != "z" && c != "Z") v.emplace_back(roomTypeName(c), c);  // "room" and "junk" name no type
    }
    for (const auto& [word, code] : std::vector<std::pair<std::string, std::string>>{
             {"bath", "a"}, {"restroom", "t"}, {"hall", "h"}, {"corridor", "h"}, {"laundry", "j"},
             {"foyer", "e"}, {"entrance", "e"}, {"lobby", "e"}, {"staircase", "s"}, {"stairway", "s"},
             {"steps", "s"}, {"den", "f"}, {"study", "o"}, {"patio", "p"}, {"deck", "y"}, {"lounge", "n"}}) {
      v.emplace_back(word, code);
    }
    std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
    return v;
  }();
  std::string lower = " ";
  for (char ch : instruction) {
    const auto u = static_cast<unsigned char>(ch);
    lower += std::isalpha(u) ? static_cast<char>(std::tolower(u)) : ' ';
  }
  lower += ' ';
  size_t bestEnd = 0;
  int8_t best = kCellUnknown;
  for (const auto& [name, code] : names) {
    const std::string needle = " " + name + " ";
    for (size_t pos = lower.find(needle); pos != std::string::npos; pos = lower.find(needle, pos + 1)) {
      // The mention ending last wins; at the same end the longer name (sorted first) wins, so
      // "dining room" is not read as "room".
      if (best == kCellUnknown || pos + needle.size() > bestEnd) {
        bestEnd = pos + needle.size();
        best = cellOfRoomCode(code);
      }
    }
  }
  return best;
}

std::vector<int8_t> localityMapFromPlan(const world::House& house, int32_t floor, double x, double y,
                                        double headingRad, const LocalityMapConfig& config) {
  config.validate();
  WINNAV_CHECK(std::isfinite(x) && std::isfinite(y) && std::isfinite(headingRad),
               "locality map: position and heading must be finite");
  std::vector<int8_t> cells(static_cast<size_t>(config.grid) * config.grid, kCellNone);
  const EgoGrid grid = config.egoGrid();
  for (int32_t r = 0; r < config.grid; ++r) {
    for (int32_t c = 0; c < config.grid; ++c) {
      double cx = 0, cy = 0;
      grid.cellCentre(x, y, headingRad, r, c, cx, cy);
      const int32_t room = house.roomAt(cx, cy, floor);
      if (room >= 0) cells[static_cast<size_t>(r) * config.grid + c] = cellOfRoomCode(house.rooms[room].type);
    }
  }
  return cells;
}

namespace {

constexpr double kSameFloorM = 1.5;

// The nearest rule for one cell centre: the type of the nearest point of the agent's floor
// within sqrt(radius2), else kCellUnknown.
int8_t nearestLabel(const std::vector<LabelledPoint>& points, double cx, double cy, double z, double radius2) {
  double best = std::numeric_limits<double>::infinity();
  int8_t type = kCellUnknown;
  for (const LabelledPoint& p : points) {
    if (std::abs(p.z - z) >= kSameFloorM) continue;  // another floor
    const double d2 = (p.x - cx) * (p.x - cx) + (p.y - cy) * (p.y - cy);
    if (d2 <= radius2 && d2 < best) best = d2, type = p.type;
  }
  return type;
}

double cross(const std::array<double, 2>& o, const std::array<double, 2>& a, const std::array<double, 2>& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

double distanceToSegment(const std::array<double, 2>& a, const std::array<double, 2>& b, double x, double y) {
  const double dx = b[0] - a[0], dy = b[1] - a[1], len2 = dx * dx + dy * dy;
  const double t = len2 > 0 ? std::clamp(((x - a[0]) * dx + (y - a[1]) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(a[0] + t * dx - x, a[1] + t * dy - y);
}

template <typename CellFn>
std::vector<int8_t> fillCells(double x, double y, double headingRad, const LocalityMapConfig& config, CellFn&& cell) {
  std::vector<int8_t> cells(static_cast<size_t>(config.grid) * config.grid, kCellUnknown);
  const EgoGrid grid = config.egoGrid();
  for (int32_t r = 0; r < config.grid; ++r) {
    for (int32_t c = 0; c < config.grid; ++c) {
      double cx = 0, cy = 0;
      grid.cellCentre(x, y, headingRad, r, c, cx, cy);
      cells[static_cast<size_t>(r) * config.grid + c] = cell(cx, cy);
    }
  }
  return cells;
}

}  // namespace

std::vector<int8_t> localityMapFromLabels(const std::vector<LabelledPoint>& points, double x,
                                          double y, double z, double headingRad,
                                          const LocalityMapConfig& config) {
  config.validate();
  WINNAV_CHECK(std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(headingRad),
               "locality map: position and heading must be finite");
  const double r2 = config.labelRadiusM * config.labelRadiusM;
  return fillCells(x, y, headingRad, config, [&](double cx, double cy) { return nearestLabel(points, cx, cy, z, r2); });
}

std::vector<std::array<double, 2>> convexHull(std::vector<std::array<double, 2>> points) {
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  // Andrew's monotone chain: the lower hull left to right, then the upper one back.
  std::vector<std::array<double, 2>> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

double distanceToHull(const std::vector<std::array<double, 2>>& hull, double x, double y) {
  if (hull.empty()) return std::numeric_limits<double>::infinity();
  if (hull.size() == 1) return std::hypot(hull[0][0] - x, hull[0][1] - y);
  bool inside = hull.size() >= 3;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % hull.size()];
    if (cross(a, b, {x, y}) < 0) inside = false;  // right of a counter-clockwise edge
    best = std::min(best, distanceToSegment(a, b, x, y));
  }
  return inside ? 0.0 : best;
}

std::vector<RoomExtent> roomExtents(const world::DescribedScan& scan, const std::vector<bool>& useViewpoint) {
  WINNAV_CHECK(useViewpoint.size() == scan.steps.size(), "room extents: ", useViewpoint.size(), " flags for ",
               scan.steps.size(), " viewpoints");
  std::vector<RoomExtent> rooms(scan.house.rooms.size());
  for (size_t r = 0; r < rooms.size(); ++r) {
    rooms[r].type = cellOfRoomCode(scan.house.rooms[r].type);
    rooms[r].zMin = std::numeric_limits<double>::infinity();
    rooms[r].zMax = -std::numeric_limits<double>::infinity();
  }
  for (size_t v = 0; v < scan.steps.size(); ++v) {
    const world::PathStep& s = scan.steps[v];
    if (s.room < 0 || !useViewpoint[v]) continue;  // excluded, or a guess
    RoomExtent& room = rooms[static_cast<size_t>(s.room)];
    room.points.push_back({s.x, s.y});
    room.zMin = std::min(room.zMin, s.z), room.zMax = std::max(room.zMax, s.z);
  }
  for (const world::Object& o : scan.house.objects) {
    if (o.room < 0 || o.room >= static_cast<int32_t>(rooms.size())) continue;
    rooms[static_cast<size_t>(o.room)].points.push_back(
        {0.5 * (o.footprint.x0 + o.footprint.x1), 0.5 * (o.footprint.y0 + o.footprint.y1)});
  }
  for (RoomExtent& room : rooms) {
    if (!std::isfinite(room.zMin)) room.points.clear();  // no labelled viewpoint: objects alone place no room
    room.hull = convexHull(room.points);
  }
  return rooms;
}

std::vector<int8_t> localityMapFromExtents(const std::vector<RoomExtent>& rooms,
                                           const std::vector<LabelledPoint>& viewpoints, double x, double y,
                                           double z, double headingRad, const LocalityMapConfig& config) {
  config.validate();
  WINNAV_CHECK(std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(headingRad),
               "locality map: position and heading must be finite");
  const double r2 = config.labelRadiusM * config.labelRadiusM;
  return fillCells(x, y, headingRad, config, [&](double cx, double cy) {
    int8_t type = kCellUnknown;
    double bestHull = kExtentMarginM, bestPoint = std::numeric_limits<double>::infinity();
    bool found = false;
    for (const RoomExtent& room : rooms) {
      if (room.points.empty() || z <= room.zMin - kSameFloorM || z >= room.zMax + kSameFloorM) continue;
      const double h = distanceToHull(room.hull, cx, cy);
      if (h > bestHull) continue;
      double p = std::numeric_limits<double>::infinity();
      for (const auto& q : room.points) p = std::min(p, std::hypot(q[0] - cx, q[1] - cy));
      if (!found || h < bestHull || p < bestPoint) found = true, bestHull = h, bestPoint = p, type = room.type;
    }
    return found ? type : nearestLabel(viewpoints, cx, cy, z, r2);
  });
}

}  // namespace winnav::knowledge
