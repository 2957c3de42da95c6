#include "winnav/world/HouseGenerator.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "winnav/core/Error.h"
#include "winnav/core/Rng.h"

namespace winnav::world {

void GeneratorConfig::validate() const {
  validateFields(*this, "generator");
  WINNAV_CHECK(minRooms <= maxRooms, "generator: minRooms must be <= maxRooms, got ", minRooms, "..", maxRooms);
}

std::string houseScanId(uint64_t seed, int32_t index) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "s%lluh%03d", static_cast<unsigned long long>(seed), index);
  return buffer;
}

namespace {

// Types the generator places in main (hallway-facing) rooms, with a floor preference:
// 0 = downstairs, 1 = upstairs, 2 = either.
struct TypeInfo {
  const char* code;
  int preferredFloor;
};
constexpr TypeInfo kMainTypes[] = {
    {"b", 1}, {"a", 2}, {"o", 2}, {"k", 0}, {"l", 0}, {"d", 0}, {"f", 2}, {"n", 2},
    {"j", 0}, {"t", 0}, {"z", 2}, {"u", 0}, {"r", 0}, {"v", 0}, {"w", 2}, {"g", 0},
    {"c", 2}, {"e", 0}, {"p", 0}, {"y", 1}, {"m", 2}, {"S", 2}};
constexpr const char* kInnerTypes[] = {"a", "c", "t"};

double pick(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }

template <typename T>
size_t weightedIndex(Rng& rng, const std::vector<T>& weights) {
  double total = 0;
  for (const T w : weights) total += static_cast<double>(w);
  double r = rng.uniform() * total;
  for (size_t i = 0; i < weights.size(); ++i) {
    r -= static_cast<double>(weights[i]);
    if (r < 0) return i;
  }
  return weights.size() - 1;
}

std::array<uint8_t, 3> tint(Rng& rng, std::array<int, 3> base, int spread) {
  std::array<uint8_t, 3> c{};
  for (size_t k = 0; k < 3; ++k) {
    c[k] = static_cast<uint8_t>(std::clamp(base[k] + static_cast<int>(rng.uniformInt(-spread, spread)), 0, 255));
  }
  return c;
}

class Builder {
 public:
  Builder(uint64_t seed, int32_t index, int32_t attempt, const GeneratorConfig& config,
          const RoomStatistics& cal)
      : rng_(Rng::forItem(seed, static_cast<uint64_t>(index) * 1000 + static_cast<uint64_t>(attempt))),
        cal_(cal),
        config_(config) {
    house_.scan = houseScanId(seed, index);
  }

  House build() {
    const int32_t target = static_cast<int32_t>(rng_.uniformInt(config_.minRooms, config_.maxRooms));
    house_.numFloors = target >= 10 && rng_.uniform() < 0.6 ? 2 : 1;
    // Split the rooms between floors; stair rooms are extra (counted in the total).
    int32_t remaining = target - (house_.numFloors == 2 ? 2 : 0);
    const double length = pick(rng_, 0, 1);
    std::vector<int32_t> perFloor(static_cast<size_t>(house_.numFloors));
    for (int32_t f = 0; f < house_.numFloors; ++f) {
      perFloor[f] = f + 1 == house_.numFloors ? remaining : remaining / 2 + (remaining % 2);
      remaining -= perFloor[f];
    }
    // Both floors share one footprint: lay out the ground floor first, reuse its length.
    double floorLength = 0;
    double stairX0 = 0;
    bool stairNorth = rng_.uniform() < 0.5;
    for (int32_t f = 0; f < house_.numFloors; ++f) {
      layoutFloor(f, std::max<int32_t>(perFloor[f], 2), floorLength, stairX0, stairNorth, length);
    }
    assignTypes();
    fixDoorRooms();
    placeStairs();
    for (Room& r : house_.rooms) decorate(r);
    for (const Room& r : house_.rooms) furnish(r);
    return house_;
  }

 private:
  struct Cell {
    int32_t room;
    bool north;
    bool isMain;
    int32_t parent;  // inner rooms: the main room they open into
  };

  int32_t addRoom(int32_t floor, Rect rect, const std::string& type) {
    Room r;
    r.id = static_cast<int32_t>(house_.rooms.size());
    r.floor = floor;
    r.rect = rect;
    r.type = type;
    house_.rooms.push_back(r);
    return r.id;
  }

  void addDoor(int32_t a, int32_t b, double x0, double y0, double x1, double y1) {
    Door d;
    d.id = static_cast<int32_t>(house_.doors.size());
    d.roomA = a;
    d.roomB = b;
    d.floor = house_.rooms[a].floor;
    d.x0 = x0, d.y0 = y0, d.x1 = x1, d.y1 = y1;
    house_.doors.push_back(d);
  }

  // A door of width w on the shared horizontal wall y between x-ranges [a0,a1] and [b0,b1].
  void doorOnHorizontal(int32_t ra, int32_t rb, double y, double lo, double hi, double w) {
    w = std::min(w, hi - lo - 0.4);  // narrow walls get narrower doors
    if (w < 0.7) return;
    const double c = pick(rng_, lo + 0.2 + w / 2, hi - 0.2 - w / 2);
    addDoor(ra, rb, c - w / 2, y, c + w / 2, y);
  }
  void doorOnVertical(int32_t ra, int32_t rb, double x, double lo, double hi, double w) {
    w = std::min(w, hi - lo - 0.4);
    if (w < 0.7) return;
    const double c = pick(rng_, lo + 0.2 + w / 2, hi - 0.2 - w / 2);
    addDoor(ra, rb, x, c - w / 2, x, c + w / 2);
  }

  void layoutFloor(int32_t floor, int32_t numRooms, double& floorLength, double& stairX0,
                   bool stairNorth, double) {
    // All floors share one footprint: row depths are drawn once.
    if (floor == 0) {
      hallDepth_ = pick(rng_, 1.5, 1.9);
      northDepth_ = pick(rng_, 3.4, 5.0);
      southDepth_ = pick(rng_, 3.2, 4.8);
    }
    const double hallDepth = hallDepth_, northDepth = northDepth_, southDepth = southDepth_;
    // Main rooms along the hallway; some get an inner room behind them.
    int32_t numInner = 0;
    for (int32_t k = 0; k < numRooms / 4; ++k) numInner += rng_.uniform() < 0.7;
    const bool splitHall = numRooms >= 7 && rng_.uniform() < 0.75;
    const bool endRoom = numRooms >= 6 && rng_.uniform() < 0.5;
    int32_t numMain = numRooms - numInner - (splitHall ? 2 : 1) - (endRoom ? 1 : 0);
    if (house_.numFloors == 2) numMain += 0;  // the stair room is added separately
    numMain = std::max(numMain, 2);
    const bool hasStairs = house_.numFloors == 2;
    const int32_t slots = numMain + (hasStairs ? 1 : 0);
    int32_t northSlots = (slots + 1) / 2, southSlots = slots - northSlots;
    if (hasStairs && !stairNorth && southSlots < 2) --northSlots, ++southSlots;  // never a row of stairs only
    std::vector<double> northW(static_cast<size_t>(northSlots)), southW(static_cast<size_t>(southSlots));
    for (auto& w : northW) w = pick(rng_, 2.8, 5.0);
    for (auto& w : southW) w = pick(rng_, 2.8, 5.0);
    const int32_t stairSlot = 0;  // the stair room is the first slot of its row
    const double stairWidth = 2.8;
    if (hasStairs) (stairNorth ? northW : southW)[stairSlot] = stairWidth;
    double northLen = 0, southLen = 0;
    for (double w : northW) northLen += w;
    for (double w : southW) southLen += w;
    double len = std::max(northLen, southLen);
    if (floor > 0) len = floorLength;  // upper floors share the footprint
    floorLength = len;
    // Stretch the rows to the hallway length.
    auto stretch = [&](std::vector<double>& ws, double total) {
      if (ws.empty()) return;
      double sum = 0;
      for (double w : ws) sum += w;
      const double fixedW = hasStairs && &ws == &(stairNorth ? northW : southW) ? stairWidth : 0;
      const double scale = (total - fixedW) / std::max(1e-6, sum - fixedW);
      for (size_t i = 0; i < ws.size(); ++i) {
        if (!(fixedW > 0 && i == static_cast<size_t>(stairSlot))) ws[i] *= scale;
      }
    };
    stretch(northW, len);
    stretch(southW, len);

    const double y0 = 0, hallY1 = hallDepth;
    // Hallway (one or two rooms).
    std::vector<int32_t> halls;
    if (splitHall) {
      const double mid = pick(rng_, 0.35, 0.65) * len;
      halls.push_back(addRoom(floor, {0, y0, mid, hallY1}, "h"));
      halls.push_back(addRoom(floor, {mid, y0, len, hallY1}, "h"));
      addDoor(halls[0], halls[1], mid, y0 + 0.1, mid, hallY1 - 0.1);  // open arch
    } else {
      halls.push_back(addRoom(floor, {0, y0, len, hallY1}, "h"));
    }
    hallways_.insert(hallways_.end(), halls.begin(), halls.end());
    auto hallAt = [&](double x) {
      for (int32_t h : halls) {
        if (x >= house_.rooms[h].rect.x0 && x <= house_.rooms[h].rect.x1) return h;
      }
      return halls.back();
    };
    int32_t innerLeft = numInner;
    for (int side = 0; side < 2; ++side) {
      const bool north = side == 0;
      const auto& ws = north ? northW : southW;
      const double depth = north ? northDepth : southDepth;
      double x = 0;
      int32_t previous = -1;
      for (size_t i = 0; i < ws.size(); ++i) {
        const double x1 = i + 1 == ws.size() ? len : x + ws[i];
        const bool isStair = hasStairs && north == stairNorth && static_cast<int32_t>(i) == stairSlot;
        Rect rect = north ? Rect{x, hallY1, x1, hallY1 + depth} : Rect{x, y0 - depth, x1, y0};
        if (isStair) {
          stairX0 = x;
          const int32_t s = addRoom(floor, rect, "s");
          stairRooms_.push_back(s);
          const double wallY = north ? hallY1 : y0;
          doorOnHorizontal(s, hallAt(0.5 * (x + x1)), wallY, x, x1, 1.2);
          previous = s;
          x = x1;
          continue;
        }
        Rect mainRect = rect;
        int32_t inner = -1;
        if (innerLeft > 0 && depth > 3.8 && rng_.uniform() < 0.6) {
          const double innerDepth = pick(rng_, 1.6, 2.2);
          Rect innerRect = rect;
          if (north) {
            mainRect.y1 = rect.y1 - innerDepth;
            innerRect.y0 = mainRect.y1;
          } else {
            mainRect.y0 = rect.y0 + innerDepth;
            innerRect.y1 = mainRect.y0;
          }
          const int32_t mainId = addRoom(floor, mainRect, "?");
          inner = addRoom(floor, innerRect, "?");
          --innerLeft;
          cells_.push_back({mainId, north, true, -1});
          cells_.push_back({inner, north, false, mainId});
          const double wallY = north ? mainRect.y1 : mainRect.y0;
          doorOnHorizontal(mainId, inner, wallY, x, x1, 0.8);
        } else {
          cells_.push_back({addRoom(floor, mainRect, "?"), north, true, -1});
        }
        const int32_t mainId = inner >= 0 ? inner - 1 : static_cast<int32_t>(house_.rooms.size()) - 1;
        const double wallY = north ? hallY1 : y0;
        doorOnHorizontal(mainId, hallAt(0.5 * (x + x1)), wallY, x, x1, 0.9);
        if (previous >= 0 && house_.rooms[previous].type != "s") {
          neighbours_.push_back({previous, mainId, x, north});
        }
        previous = mainId;
        x = x1;
      }
    }
    if (endRoom) {
      const double w = pick(rng_, 3.5, 5.0);
      const int32_t end = addRoom(floor, {-w, y0 - southDepth, 0, hallY1 + northDepth}, "?");
      cells_.push_back({end, true, true, -1});
      doorOnVertical(end, halls.front(), 0, y0, hallY1, 1.1);
      endRooms_.push_back(end);
    }
  }

  // Type of main rooms by calibrated frequency, with floor preference; inner rooms and doors
  // between neighbouring rooms by calibrated adjacency.
  void assignTypes() {
    std::map<std::string, int32_t> placed;
    std::vector<size_t> mains;
    for (size_t i = 0; i < cells_.size(); ++i) {
      if (cells_[i].isMain) mains.push_back(i);
    }
    // Essentials first: kitchen, living room and a bathroom downstairs, a bedroom somewhere.
    std::vector<std::string> essentials{"k", "b", "a"};
    if (mains.size() >= 5) essentials.push_back("l");
    if (mains.size() >= 8) essentials.push_back("d");
    if (mains.size() >= 7) essentials.push_back("b");
    std::vector<size_t> order = mains;
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[static_cast<size_t>(rng_.uniformInt(0, static_cast<int64_t>(i) - 1))]);
    size_t next = 0;
    for (const std::string& t : essentials) {
      if (next >= order.size()) break;
      // Prefer a room on the preferred floor of the type.
      const int pref = t == "b" ? house_.numFloors - 1 : 0;
      size_t best = next;
      for (size_t j = next; j < order.size(); ++j) {
        if (house_.rooms[cells_[order[j]].room].floor == pref) { best = j; break; }
      }
      std::swap(order[next], order[best]);
      house_.rooms[cells_[order[next]].room].type = t;
      ++placed[t];
      ++next;
    }
    for (size_t j = next; j < order.size(); ++j) {
      Room& room = house_.rooms[cells_[order[j]].room];
      std::vector<double> w;
      for (const TypeInfo& info : kMainTypes) {
        double count = static_cast<double>(roomCount(info.code));
        if (info.preferredFloor != 2 && house_.numFloors == 2) {
          count *= info.preferredFloor == room.floor ? 1.6 : 0.15;
        }
        // Kitchens, living and dining rooms rarely repeat within one home.
        if (placed[info.code] > 0 && (std::string(info.code) == "k" || std::string(info.code) == "l" ||
                                      std::string(info.code) == "d" || std::string(info.code) == "g")) {
          count *= 0.05;
        }
        // Many bathrooms are en-suite (inner rooms), so fewer open onto hallways.
        if (std::string(info.code) == "a") count *= 0.6;
        w.push_back(count + 0.5);
      }
      room.type = kMainTypes[weightedIndex(rng_, w)].code;
      ++placed[room.type];
    }
    for (const size_t i : mains) {
      (void)i;
    }
    for (const Cell& c : cells_) {
      if (c.isMain) continue;
      const std::string& parent = house_.rooms[c.parent].type;
      std::vector<double> w;
      for (const char* t : kInnerTypes) w.push_back(static_cast<double>(cal_.adjacency(parent, t)) + 0.5);
      house_.rooms[c.room].type = kInnerTypes[weightedIndex(rng_, w)];
    }
    // Doors between neighbouring rooms of a row, as often as such types are adjacent in real
    // homes relative to how often the first opens onto a hallway.
    for (const auto& n : neighbours_) {
      const Room& a = house_.rooms[n.a];
      const Room& b = house_.rooms[n.b];
      const double pair = static_cast<double>(cal_.adjacency(a.type, b.type));
      const double viaHall = static_cast<double>(cal_.adjacency(a.type, "h") + cal_.adjacency(b.type, "h")) / 2 + 1;
      const double p = std::clamp(pair / viaHall, 0.03, 0.9);
      if (rng_.uniform() < p) {
        const double lo = std::max(a.rect.y0, b.rect.y0), hi = std::min(a.rect.y1, b.rect.y1);
        const size_t before = house_.doors.size();
        doorOnVertical(n.a, n.b, n.x, lo, hi, 0.9);
        // Open-plan living spaces often reach the hallway only through their neighbour.
        const auto openPlan = [](const std::string& t) { return t == "k" || t == "d" || t == "l" || t == "f" || t == "n"; };
        if (house_.doors.size() > before && openPlan(b.type) && rng_.uniform() < 0.6) dropHallDoor(n.b, n.a);
      }
    }
    // A ground-floor room closing the hallway becomes the entryway in most houses.
    if (!endRooms_.empty() && house_.rooms[endRooms_.front()].floor == 0 && rng_.uniform() < 0.7) {
      house_.rooms[endRooms_.front()].type = "e";
    }
    // Front door: the entryway if there is one, else a living room or a ground-floor hallway.
    int32_t front = -1;
    for (const char* t : {"e", "l"}) {
      for (const Room& r : house_.rooms) {
        if (front < 0 && r.floor == 0 && r.type == t) front = r.id;
      }
    }
    if (front < 0) front = hallways_.front();
    if (!frontDoor(front)) frontDoor(hallways_.front());
  }

  // A door to the outside on an exterior wall of `room` (its first edge with no room beyond).
  bool frontDoor(int32_t room) {
    const Rect& r = house_.rooms[room].rect;
    const int32_t floor = house_.rooms[room].floor;
    auto outside = [&](double x, double y) {
      for (const Room& other : house_.rooms) {
        if (other.floor == floor && other.id != room && other.rect.contains(x, y)) return false;
      }
      return true;
    };
    const size_t before = house_.doors.size();
    if (outside(r.x0 - 0.05, r.centerY()) && outside(r.x0 - 0.05, r.y0 + 0.6) && outside(r.x0 - 0.05, r.y1 - 0.6)) {
      doorOnVertical(room, -1, r.x0, r.y0, r.y1, 1.0);
    } else if (outside(r.x1 + 0.05, r.centerY()) && outside(r.x1 + 0.05, r.y0 + 0.6) && outside(r.x1 + 0.05, r.y1 - 0.6)) {
      doorOnVertical(room, -1, r.x1, r.y0, r.y1, 1.0);
    } else if (outside(r.centerX(), r.y0 - 0.05) && outside(r.x0 + 0.6, r.y0 - 0.05) && outside(r.x1 - 0.6, r.y0 - 0.05)) {
      doorOnHorizontal(room, -1, r.y0, r.x0, r.x1, 1.0);
    } else if (outside(r.centerX(), r.y1 + 0.05) && outside(r.x0 + 0.6, r.y1 + 0.05) && outside(r.x1 - 0.6, r.y1 + 0.05)) {
      doorOnHorizontal(room, -1, r.y1, r.x0, r.x1, 1.0);
    }
    return house_.doors.size() > before;
  }

  // A door's second room is whatever lies on the far side of its opening (a wall can border
  // two hallway rooms; the opening decides which one the door opens onto).
  void fixDoorRooms() {
    for (Door& d : house_.doors) {
      const Rect& a = house_.rooms[d.roomA].rect;
      double x = d.centerX(), y = d.centerY();
      if (d.vertical()) {
        x += std::abs(d.x0 - a.x0) < 1e-9 ? -0.05 : 0.05;
      } else {
        y += std::abs(d.y0 - a.y0) < 1e-9 ? -0.05 : 0.05;
      }
      int32_t other = -1;
      for (const Room& r : house_.rooms) {
        if (r.floor == d.floor && r.id != d.roomA && r.rect.contains(x, y)) other = r.id;
      }
      d.roomB = other;
      if (other < 0) continue;
      // Keep the opening on the wall the two rooms share (a door can straddle the point where
      // a split hallway changes room): slide it inside their overlap, shrinking if needed.
      const Rect& b = house_.rooms[other].rect;
      const double lo = (d.vertical() ? std::max(a.y0, b.y0) : std::max(a.x0, b.x0)) + 0.1;
      const double hi = (d.vertical() ? std::min(a.y1, b.y1) : std::min(a.x1, b.x1)) - 0.1;
      double& s0 = d.vertical() ? d.y0 : d.x0;
      double& s1 = d.vertical() ? d.y1 : d.x1;
      const double w = std::min(s1 - s0, hi - lo);
      if (s0 < lo) s0 = lo, s1 = lo + w;
      if (s1 > hi) s1 = hi, s0 = hi - w;
    }
  }

  // Removes `room`'s door to a hallway, if `via` keeps one of its own.
  void dropHallDoor(int32_t room, int32_t via) {
    auto hallDoor = [&](int32_t r) {
      for (size_t i = 0; i < house_.doors.size(); ++i) {
        const Door& d = house_.doors[i];
        const int32_t other = d.roomA == r ? d.roomB : d.roomB == r ? d.roomA : -2;
        if (other >= 0 && house_.rooms[other].type == "h") return static_cast<int64_t>(i);
      }
      return int64_t{-1};
    };
    const int64_t mine = hallDoor(room);
    if (mine < 0 || hallDoor(via) < 0) return;
    house_.doors.erase(house_.doors.begin() + mine);
    for (size_t i = 0; i < house_.doors.size(); ++i) house_.doors[i].id = static_cast<int32_t>(i);
  }

  int64_t roomCount(const std::string& code) const {
    const auto it = cal_.roomCounts.find(code);
    return it == cal_.roomCounts.end() ? 0 : it->second;
  }

  void placeStairs() {
    if (stairRooms_.size() != 2) return;
    Stairs s;
    s.lowerRoom = stairRooms_[0];
    s.upperRoom = stairRooms_[1];
    const Rect& r = house_.rooms[s.lowerRoom].rect;
    // A 1.1 m wide flight along the far wall, rising towards +x, with a landing of 1 m in
    // front of its foot.
    const bool north = r.y0 >= 0;
    s.rect = north ? Rect{r.x0 + 1.0, r.y1 - 1.2, r.x1 - 0.1, r.y1 - 0.1}
                   : Rect{r.x0 + 1.0, r.y0 + 0.1, r.x1 - 0.1, r.y0 + 1.2};
    s.ascendsAlongX = true;
    house_.stairs.push_back(s);
  }

  void decorate(Room& r) {
    static const std::map<std::string, Material> floors = {
        {"a", Material::kTile}, {"t", Material::kTile}, {"k", Material::kTile}, {"j", Material::kTile},
        {"b", Material::kCarpet}, {"c", Material::kCarpet}, {"o", Material::kCarpet},
        {"g", Material::kStone}, {"u", Material::kStone}, {"e", Material::kStone}};
    const auto it = floors.find(r.type);
    r.floorMaterial = it == floors.end() ? Material::kWood : it->second;
    r.wallMaterial = r.type == "a" || r.type == "t" ? Material::kTile : Material::kPaint;
    r.wallColour = tint(rng_, {215, 205, 185}, 35);
    r.floorColour = r.floorMaterial == Material::kWood ? tint(rng_, {140, 100, 65}, 25)
                    : r.floorMaterial == Material::kCarpet ? tint(rng_, {120, 110, 130}, 40)
                                                          : tint(rng_, {170, 170, 165}, 30);
  }

  // Places an object of footprint (w × d) against a wall or in the middle of the room.
  bool place(const Room& room, const char* category, const char* name, double w, double d,
             double z0, double z1, Material m, std::array<int, 3> colour, bool againstWall,
             bool blocks = true) {
    const Rect& r = room.rect;
    for (int attempt = 0; attempt < 12; ++attempt) {
      double ow = w, od = d;
      if (rng_.uniform() < 0.5) std::swap(ow, od);
      if (ow > r.width() - 0.4 || od > r.depth() - 0.4) continue;
      double x0 = pick(rng_, r.x0 + 0.15, r.x1 - 0.15 - ow);
      double y0 = pick(rng_, r.y0 + 0.15, r.y1 - 0.15 - od);
      if (againstWall) {
        switch (rng_.uniformInt(0, 3)) {
          case 0: x0 = r.x0 + 0.02; break;
          case 1: x0 = r.x1 - 0.02 - ow; break;
          case 2: y0 = r.y0 + 0.02; break;
          default: y0 = r.y1 - 0.02 - od; break;
        }
      }
      const Rect fp{x0, y0, x0 + ow, y0 + od};
      if (blocks && !clearOf(fp, room)) continue;
      Object o;
      o.objId = static_cast<int64_t>(house_.objects.size());
      o.category = category;
      o.name = name;
      o.room = room.id;
      o.floor = room.floor;
      o.footprint = fp;
      o.z0 = z0;
      o.z1 = z1;
      o.material = m;
      o.colour = tint(rng_, colour, 25);
      o.blocksWalking = blocks;
      house_.objects.push_back(o);
      return true;
    }
    return false;
  }

  // Free of other blocking objects, of door approaches and of the stair flight.
  bool clearOf(const Rect& fp, const Room& room) const {
    auto overlaps = [](const Rect& a, const Rect& b, double margin) {
      return a.x0 < b.x1 + margin && b.x0 < a.x1 + margin && a.y0 < b.y1 + margin && b.y0 < a.y1 + margin;
    };
    for (const Object& o : house_.objects) {
      if (o.room == room.id && o.blocksWalking && overlaps(fp, o.footprint, 0.5)) return false;
    }
    for (const Door& d : house_.doors) {
      if (d.roomA != room.id && d.roomB != room.id) continue;
      const Rect zone{std::min(d.x0, d.x1) - 1.0, std::min(d.y0, d.y1) - 1.0,
                      std::max(d.x0, d.x1) + 1.0, std::max(d.y0, d.y1) + 1.0};
      if (overlaps(fp, zone, 0)) return false;
    }
    for (const Stairs& s : house_.stairs) {
      if ((s.lowerRoom == room.id || s.upperRoom == room.id) && overlaps(fp, s.rect, 0.3)) return false;
    }
    return true;
  }

  void furnish(const Room& r) {
    using M = Material;
    const std::string& t = r.type;
    auto wallThing = [&](const char* cat, const char* name, double w, double z0, double z1, M m,
                         std::array<int, 3> c) { place(r, cat, name, w, 0.05, z0, z1, m, c, true, false); };
    if (t == "b") {
      place(r, "bed", "bed", 1.6, 2.0, 0, 0.55, M::kFabric, {200, 200, 215}, true);
      if (!house_.objects.empty() && house_.objects.back().category == "bed") {
        const Object bed = house_.objects.back();
        Object pillow = bed;
        pillow.objId = static_cast<int64_t>(house_.objects.size());
        pillow.category = "cushion";
        pillow.name = "pillow";
        pillow.footprint = {bed.footprint.centerX() - 0.3, bed.footprint.centerY() - 0.2,
                            bed.footprint.centerX() + 0.3, bed.footprint.centerY() + 0.2};
        pillow.z0 = 0.55;
        pillow.z1 = 0.7;
        pillow.blocksWalking = false;
        pillow.colour = tint(rng_, {235, 235, 230}, 15);
        house_.objects.push_back(pillow);
      }
      place(r, "furniture", "wardrobe", 1.0, 0.6, 0, 2.0, M::kWood, {120, 85, 55}, true);
      place(r, "lighting", "lamp", 0.4, 0.4, 0, 1.4, M::kMetal, {230, 210, 150}, true);
      wallThing("picture", "picture", 0.8, 1.3, 1.9, M::kScreen, {90, 120, 160});
    } else if (t == "a") {
      place(r, "toilet", "toilet", 0.45, 0.7, 0, 0.8, M::kCeramic, {240, 240, 240}, true);
      place(r, "sink", "sink", 0.6, 0.5, 0, 0.9, M::kCeramic, {235, 235, 240}, true);
      if (!place(r, "bathtub", "bathtub", 0.8, 1.7, 0, 0.6, M::kCeramic, {245, 245, 245}, true)) {
        place(r, "shower", "shower", 0.9, 0.9, 0, 2.0, M::kGlass, {190, 210, 220}, true);
      }
      wallThing("mirror", "mirror", 0.6, 1.1, 1.8, M::kGlass, {200, 220, 230});
    } else if (t == "t") {
      place(r, "toilet", "toilet", 0.45, 0.7, 0, 0.8, M::kCeramic, {240, 240, 240}, true);
      place(r, "sink", "sink", 0.5, 0.4, 0, 0.9, M::kCeramic, {235, 235, 240}, true);
    } else if (t == "k") {
      place(r, "appliances", "refrigerator", 0.8, 0.7, 0, 1.9, M::kMetal, {210, 210, 215}, true);
      place(r, "appliances", "stove", 0.7, 0.6, 0, 0.9, M::kMetal, {60, 60, 60}, true);
      place(r, "counter", "counter", 1.8, 0.6, 0, 0.9, M::kStone, {180, 170, 160}, true);
      place(r, "table", "kitchen table", 1.2, 0.8, 0, 0.75, M::kWood, {150, 110, 70}, false);
    } else if (t == "d") {
      place(r, "table", "dining table", 1.8, 1.0, 0, 0.75, M::kWood, {130, 90, 55}, false);
      for (int k = 0; k < 2; ++k) place(r, "chair", "chair", 0.5, 0.5, 0, 0.95, M::kWood, {110, 80, 50}, false, false);
      wallThing("picture", "painting", 1.0, 1.3, 2.0, M::kScreen, {150, 90, 60});
    } else if (t == "l" || t == "f" || t == "n" || t == "v") {
      place(r, "sofa", "sofa", 2.0, 0.9, 0, 0.85, M::kFabric, {90, 100, 130}, true);
      place(r, "chair", "armchair", 0.9, 0.9, 0, 0.9, M::kFabric, {140, 80, 70}, false);
      place(r, "table", "coffee table", 1.0, 0.6, 0, 0.45, M::kWood, {120, 85, 55}, false, false);
      place(r, "tv_monitor", "tv", 1.2, 0.3, 0.5, 1.2, M::kScreen, {30, 30, 35}, true);
      place(r, "plant", "plant", 0.5, 0.5, 0, 1.3, M::kPlant, {60, 130, 60}, true);
      place(r, "lighting", "lamp", 0.4, 0.4, 0, 1.6, M::kMetal, {230, 210, 150}, true);
      wallThing("window", "window", 1.2, 0.9, 2.1, M::kGlass, {170, 200, 230});
    } else if (t == "o") {
      place(r, "table", "desk", 1.4, 0.7, 0, 0.75, M::kWood, {140, 100, 60}, true);
      place(r, "chair", "office chair", 0.6, 0.6, 0, 1.0, M::kFabric, {40, 40, 45}, false, false);
      place(r, "shelving", "bookshelf", 1.0, 0.35, 0, 2.0, M::kWood, {110, 75, 45}, true);
      place(r, "plant", "plant", 0.4, 0.4, 0, 1.0, M::kPlant, {60, 130, 60}, true);
    } else if (t == "c") {
      place(r, "shelving", "shelf", 1.0, 0.4, 0, 2.0, M::kWood, {160, 130, 100}, true);
    } else if (t == "j" || t == "u") {
      place(r, "appliances", "washing machine", 0.65, 0.65, 0, 0.9, M::kMetal, {230, 230, 230}, true);
      place(r, "cabinet", "cabinet", 1.0, 0.5, 0, 1.0, M::kWood, {170, 150, 120}, true);
    } else if (t == "s") {
      wallThing("picture", "picture", 0.7, 1.3, 1.9, M::kScreen, {140, 110, 90});
    } else if (t == "h" || t == "e") {
      wallThing("picture", "picture", 0.7, 1.3, 1.9, M::kScreen, {120, 100, 150});
      place(r, "plant", "plant", 0.4, 0.4, 0, 1.1, M::kPlant, {60, 130, 60}, true);
    } else if (t == "g" || t == "w" || t == "r") {
      place(r, "gym_equipment", t == "g" ? "workbench" : "exercise machine", 1.2, 0.7, 0, 1.1,
            M::kMetal, {80, 80, 90}, true);
      place(r, "cabinet", "cabinet", 1.0, 0.5, 0, 1.0, M::kWood, {170, 150, 120}, true);
    } else {
      place(r, "table", "table", 1.0, 0.7, 0, 0.75, M::kWood, {140, 100, 60}, false);
      place(r, "chair", "chair", 0.5, 0.5, 0, 0.95, M::kWood, {110, 80, 50}, false, false);
    }
    // Open door leaves flush against the wall beside each door of the room.
    for (const Door& d : house_.doors) {
      if (d.roomA != r.id || d.widthM() < 0.85 || d.widthM() > 1.05) continue;
      Object leaf;
      leaf.objId = static_cast<int64_t>(house_.objects.size());
      leaf.category = "door";
      leaf.name = "door";
      leaf.room = r.id;
      leaf.floor = r.floor;
      const bool inside = d.vertical() ? (d.x0 > r.rect.x0 + 0.01 ? false : true) : (d.y0 > r.rect.y0 + 0.01 ? false : true);
      const double s = inside ? 1 : -1;
      if (d.vertical()) {
        leaf.footprint = {std::min(d.x0, d.x0 + s * 0.05), d.y1, std::max(d.x0, d.x0 + s * 0.05), d.y1 + d.widthM()};
      } else {
        leaf.footprint = {d.x1, std::min(d.y0, d.y0 + s * 0.05), d.x1 + d.widthM(), std::max(d.y0, d.y0 + s * 0.05)};
      }
      if (!r.rect.contains(leaf.footprint.centerX(), leaf.footprint.centerY())) continue;
      leaf.z0 = 0;
      leaf.z1 = 2.05;
      leaf.material = Material::kWood;
      leaf.colour = tint(rng_, {235, 230, 220}, 15);
      leaf.blocksWalking = false;
      house_.objects.push_back(leaf);
    }
  }

  struct Neighbour {
    int32_t a, b;
    double x;
    bool north;
  };

  Rng rng_;
  const RoomStatistics& cal_;
  GeneratorConfig config_;
  House house_;
  std::vector<Cell> cells_;
  std::vector<Neighbour> neighbours_;
  std::vector<int32_t> hallways_, stairRooms_, endRooms_;
  double hallDepth_ = 1.6, northDepth_ = 4, southDepth_ = 4;
};

}  // namespace

House generateHouse(uint64_t seed, int32_t index, int32_t attempt, const GeneratorConfig& config,
                    const RoomStatistics& calibration) {
  config.validate();
  Builder builder(seed, index, attempt, config, calibration);
  return builder.build();
}

}  // namespace winnav::world
