#include "winnav/knowledge/LocalityMap.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "winnav/core/Error.h"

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

std::vector<int8_t> localityMapFromLabels(const std::vector<LabelledPoint>& points, double x,
                                          double y, double z, double headingRad,
                                          const LocalityMapConfig& config) {
  config.validate();
  WINNAV_CHECK(std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(headingRad),
               "locality map: position and heading must be finite");
  std::vector<int8_t> cells(static_cast<size_t>(config.grid) * config.grid, kCellUnknown);
  const double r2 = config.labelRadiusM * config.labelRadiusM;
  const EgoGrid grid = config.egoGrid();
  for (int32_t r = 0; r < config.grid; ++r) {
    for (int32_t c = 0; c < config.grid; ++c) {
      double cx = 0, cy = 0;
      grid.cellCentre(x, y, headingRad, r, c, cx, cy);
      double best = std::numeric_limits<double>::infinity();
      for (const LabelledPoint& p : points) {
        if (std::abs(p.z - z) >= 1.5) continue;  // another floor
        const double d2 = (p.x - cx) * (p.x - cx) + (p.y - cy) * (p.y - cy);
        if (d2 <= r2 && d2 < best) {
          best = d2;
          cells[static_cast<size_t>(r) * config.grid + c] = p.type;
        }
      }
    }
  }
  return cells;
}

}  // namespace winnav::knowledge
