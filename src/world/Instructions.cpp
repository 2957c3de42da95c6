#include "winnav/world/Instructions.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "winnav/core/Angles.h"
#include "winnav/core/Error.h"
#include "winnav/core/RoomTypes.h"

namespace winnav::world {

namespace {

constexpr double kClimbMinDzM = 1.5;       // a floor change, as the brief of the data defines it
constexpr double kClimbSegmentDzM = 0.25;  // a segment this steep is part of a flight
constexpr double kTurnMinRad = degToRad(30);
constexpr double kLandmarkMaxDistM = 1.5;
constexpr double kStopObjectMaxDistM = 2.0;
constexpr int kMinWords = 15;
constexpr int kMaxWords = 60;

bool chance(Rng& rng, double p) { return rng.uniform() < p; }

std::string pick(const std::vector<std::string>& options, Rng& rng) {
  return options[static_cast<size_t>(rng.uniformInt(0, static_cast<int64_t>(options.size()) - 1))];
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> splitWords(const std::string& s) {
  std::vector<std::string> words;
  std::istringstream in(s);
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

int wordCount(const std::string& s) { return static_cast<int>(splitWords(s).size()); }

std::string joinWords(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : " ") + w;
  return out;
}

// Replaces every "{o}" in `pattern` by `value`.
std::string fill(const std::string& pattern, const std::string& key, const std::string& value) {
  std::string out = pattern;
  for (size_t at = out.find(key); at != std::string::npos; at = out.find(key, at + value.size()))
    out.replace(at, key.size(), value);
  return out;
}

// Whole-word occurrence of `phrase` (several words allowed) in `words`.
bool hasPhrase(const std::vector<std::string>& words, const std::vector<std::string>& phrase,
               size_t* at = nullptr) {
  if (phrase.empty() || phrase.size() > words.size()) return false;
  for (size_t i = 0; i + phrase.size() <= words.size(); ++i) {
    if (std::equal(phrase.begin(), phrase.end(), words.begin() + static_cast<std::ptrdiff_t>(i))) {
      if (at) *at = i;
      return true;
    }
  }
  return false;
}

void checkRoom(const House& house, int32_t room, const std::string& what) {
  WINNAV_CHECK(room >= 0 && room < static_cast<int32_t>(house.rooms.size()), what, ": room id ",
               room, " is not a room of house '", house.scan, "' (", house.rooms.size(), " rooms)");
}

const std::string& roomName(const House& house, int32_t room) {
  return roomTypeName(house.rooms[static_cast<size_t>(room)].type);
}
bool roomIs(const House& house, int32_t room, const char* code) {
  return house.rooms[static_cast<size_t>(room)].type == code;
}

// Heading of the horizontal vector (dx, dy): radians from +y towards +x.
double headingOf(double dx, double dy) { return std::atan2(dx, dy); }
// Wraps into (−π, π]; positive means turning right.
double wrapPi(double rad) {
  double r = wrapTwoPi(rad);
  return r > kPi ? r - kTwoPi : r;
}

double rectDistance(const Rect& r, double x, double y) {
  const double dx = std::max({r.x0 - x, 0.0, x - r.x1});
  const double dy = std::max({r.y0 - y, 0.0, y - r.y1});
  return std::hypot(dx, dy);
}
double rectRectDistance(const Rect& a, const Rect& b) {
  const double dx = std::max({a.x0 - b.x1, 0.0, b.x0 - a.x1});
  const double dy = std::max({a.y0 - b.y1, 0.0, b.y0 - a.y1});
  return std::hypot(dx, dy);
}

// Things annotators do not use as landmarks: structure, clutter classes, ceiling fixtures.
bool landmarkWorthy(const Object& o) {
  static const std::vector<std::string> kSkip = {
      "wall", "floor",   "ceiling", "door",      "beam",   "column",      "railing", "blinds",
      "misc", "objects", "void",    "unlabeled", "stairs", "board_panel", "clothes", ""};
  if (std::find(kSkip.begin(), kSkip.end(), o.category) != kSkip.end()) return false;
  return o.z0 < 1.6;  // lights and fans hanging from the ceiling are not walked past
}

enum class Turn { kStraight, kSlightLeft, kSlightRight, kLeft, kRight, kAround };

Turn classify(double deltaRad) {
  const double a = std::abs(deltaRad);
  if (a < degToRad(20)) return Turn::kStraight;
  if (a > degToRad(140)) return Turn::kAround;
  if (a < degToRad(55)) return deltaRad < 0 ? Turn::kSlightLeft : Turn::kSlightRight;
  return deltaRad < 0 ? Turn::kLeft : Turn::kRight;
}

std::string turnPhrase(Turn t, Rng& rng) {
  switch (t) {
    case Turn::kLeft:
      return pick(
          {"turn left", "turn left", "take a left", "make a left", "go left", "turn to your left"},
          rng);
    case Turn::kRight:
      return pick({"turn right", "turn right", "take a right", "make a right", "go right",
                   "turn to your right"},
                  rng);
    case Turn::kSlightLeft:
      return pick({"bear left", "veer left", "take a slight left", "go slightly left",
                   "turn slightly left"},
                  rng);
    case Turn::kSlightRight:
      return pick({"bear right", "veer right", "take a slight right", "go slightly right",
                   "turn slightly right"},
                  rng);
    case Turn::kAround:
      return pick({"turn around", "turn around", "turn all the way around",
                   "turn to face the opposite direction"},
                  rng);
    case Turn::kStraight:
      break;
  }
  return pick({"go straight", "walk forward", "walk straight ahead", "head straight", "go forward"},
              rng);
}

// ---- Path analysis (no randomness) -------------------------------------------------------

struct Candidate {
  size_t object = 0;  // index into House::objects
  double distM = 0;
  int side = 0;  // −1 left, +1 right of the walking direction, 0 ahead / unknown
};

enum class Kind { kDoor = 0, kClimb = 1, kTurn = 2, kMove = 3, kLandmark = 4, kStop = 5 };

struct Event {
  Kind kind = Kind::kTurn;
  int32_t node = 0;
  // kTurn
  Turn turn = Turn::kStraight;
  bool initial = false;
  bool afterClimb = false;
  bool climbUp = true;
  // kDoor: fromRoom → toRoom; kMove / kStop: toRoom is the room
  int32_t fromRoom = -1, toRoom = -1;
  bool viaDoor = false;
  bool firstDoor = false;
  bool climbFollows = false;
  // kClimb
  int32_t flights = 1;
  std::vector<int32_t> stairRooms;  // 's' rooms of the climb, named by "the stairs"
  int32_t endFloor = 0;
  // kLandmark / kStop candidates, closest first
  std::vector<Candidate> candidates;
  // kStop
  bool stopAtStairs = false;  // the path ends with the climb
  bool stopInDoorway = false;
};

struct Climb {
  int32_t a = 0, b = 0;  // nodes: bottom (or top) where the flight starts, where it ends
  bool up = true;
};

struct Analysis {
  std::vector<Event> events;
};

double hdist(const PathStep& p, const PathStep& q) { return std::hypot(q.x - p.x, q.y - p.y); }

Analysis analyse(const House& house, const std::vector<PathStep>& path, double startHeadingRad) {
  const int32_t n = static_cast<int32_t>(path.size());
  Analysis an;

  // Climbs: maximal runs of steep segments of one sign, or single jumps, rising > 1.5 m.
  std::vector<Climb> climbs;
  for (int32_t i = 0; i + 1 < n;) {
    const double dz = path[i + 1].z - path[i].z;
    if (std::abs(dz) <= kClimbSegmentDzM) {
      ++i;
      continue;
    }
    int32_t j = i + 1;
    while (j + 1 < n) {
      const double dz2 = path[j + 1].z - path[j].z;
      if (std::abs(dz2) <= kClimbSegmentDzM || (dz2 > 0) != (dz > 0)) break;
      ++j;
    }
    if (std::abs(path[j].z - path[i].z) > kClimbMinDzM) climbs.push_back({i, j, dz > 0});
    i = j;
  }
  auto climbContaining = [&](int32_t k) -> const Climb* {  // k strictly after a, up to b
    for (const Climb& c : climbs)
      if (k > c.a && k <= c.b) return &c;
    return nullptr;
  };

  // Horizontal direction leaving node k: towards the first node at least 1 m away.
  auto dirOut = [&](int32_t k, double* dx, double* dy) {
    int32_t j = k + 1;
    while (j < n - 1 && hdist(path[k], path[j]) < 1.0) ++j;
    *dx = path[j].x - path[k].x;
    *dy = path[j].y - path[k].y;
    return std::hypot(*dx, *dy) > 0.05;
  };

  std::vector<double> along(static_cast<size_t>(n), 0.0);  // horizontal path length to node k
  for (int32_t k = 1; k < n; ++k) along[k] = along[k - 1] + hdist(path[k - 1], path[k]);

  // Raw turns between straight stretches.
  struct RawTurn {
    int32_t node;
    double deltaRad;
    const Climb* afterClimb;
  };
  std::vector<RawTurn> raw;
  int32_t anchor = 0;
  for (int32_t k = 1; k + 1 < n; ++k) {
    const Climb* inClimb = climbContaining(k);
    if (inClimb && k < inClimb->b) continue;
    // Coming off a flight, the walking direction is the flight's.
    const int32_t from = inClimb ? inClimb->a : anchor;
    double ix = path[k].x - path[from].x, iy = path[k].y - path[from].y;
    if (std::hypot(ix, iy) < 0.3) {
      ix = path[k].x - path[k - 1].x;
      iy = path[k].y - path[k - 1].y;
    }
    double ox, oy;
    const bool haveOut = dirOut(k, &ox, &oy);
    if (std::hypot(ix, iy) > 0.05 && haveOut) {
      const double delta = wrapPi(headingOf(ox, oy) - headingOf(ix, iy));
      if (std::abs(delta) > kTurnMinRad) {
        raw.push_back({k, delta, inClimb});
        anchor = k;
      }
    }
    if (inClimb) anchor = k;
  }

  // Initial turn relative to the start heading; a turn in the first metre belongs to it.
  double initialDelta = 0;
  bool initialKnown = false;
  {
    double dx, dy;
    if (dirOut(0, &dx, &dy)) {
      initialDelta = wrapPi(headingOf(dx, dy) - startHeadingRad);
      initialKnown = true;
    }
  }
  size_t firstTurn = 0;
  while (firstTurn < raw.size() && along[raw[firstTurn].node] < 1.0 && !raw[firstTurn].afterClimb &&
         initialKnown) {
    initialDelta = wrapPi(initialDelta + raw[firstTurn].deltaRad);
    ++firstTurn;
  }
  {
    Event e;
    e.kind = Kind::kTurn;
    e.node = 0;
    e.initial = true;
    e.turn = initialKnown ? classify(initialDelta) : Turn::kStraight;
    an.events.push_back(e);
  }

  // Turns less than 1.5 m apart (a jog through a doorway) read as one: their sum, said at the
  // last of them, so after the door it goes through ("exit the bedroom and turn left").
  auto climbBetween = [&](int32_t p, int32_t q) {
    for (const Climb& c : climbs)
      if (c.a >= p && c.a < q) return true;
    return false;
  };
  for (size_t i = firstTurn; i < raw.size();) {
    size_t j = i;
    double sum = raw[i].deltaRad;
    const Climb* climb = raw[i].afterClimb;
    while (j + 1 < raw.size() && along[raw[j + 1].node] - along[raw[j].node] < 1.5 &&
           !raw[j + 1].afterClimb && !climbBetween(raw[j].node, raw[j + 1].node)) {
      ++j;
      sum = wrapPi(sum + raw[j].deltaRad);
    }
    if (std::abs(sum) > kTurnMinRad || climb) {
      Event e;
      e.kind = Kind::kTurn;
      e.node = raw[j].node;
      e.turn = classify(sum);
      e.afterClimb = climb != nullptr && (e.turn != Turn::kStraight);
      e.climbUp = climb ? climb->up : true;
      if (e.turn != Turn::kStraight) an.events.push_back(e);
    }
    i = j + 1;
  }

  // Climbs.
  for (const Climb& c : climbs) {
    Event e;
    e.kind = Kind::kClimb;
    e.node = c.a;
    e.climbUp = c.up;
    e.flights =
        std::max<int32_t>(1, static_cast<int32_t>(std::lround(std::abs(path[c.b].z - path[c.a].z) /
                                                              std::max(house.floorHeightM, 0.5))));
    for (int32_t k = c.a; k <= c.b; ++k) {
      const int32_t r = path[k].room;
      if (roomIs(house, r, "s") &&
          std::find(e.stairRooms.begin(), e.stairRooms.end(), r) == e.stairRooms.end())
        e.stairRooms.push_back(r);
    }
    e.endFloor = house.rooms[static_cast<size_t>(path[c.b].room)].floor;
    an.events.push_back(e);
  }

  // Room changes on one floor: doors.
  bool first = true;
  for (int32_t k = 1; k < n; ++k) {
    const int32_t a = path[k - 1].room, b = path[k].room;
    if (a == b || climbContaining(k)) continue;
    Event e;
    e.kind = Kind::kDoor;
    e.node = k;
    e.fromRoom = a;
    e.toRoom = b;
    e.firstDoor = first;
    first = false;
    for (const Door& d : house.doors)
      if ((d.roomA == a && d.roomB == b) || (d.roomA == b && d.roomB == a)) e.viaDoor = true;
    for (const Climb& c : climbs)
      if (c.a >= k && c.a <= k + 2) e.climbFollows = true;
    an.events.push_back(e);
  }

  // Rooms walked through (runs of one room) with their landmarks.
  std::vector<bool> stopObject(house.objects.size(), false);
  {
    // Stop candidates first, so that landmarks can leave them for the stop.
    const PathStep& last = path[static_cast<size_t>(n - 1)];
    Event e;
    e.kind = Kind::kStop;
    e.node = n - 1;
    e.toRoom = last.room;
    for (size_t i = 0; i < house.objects.size(); ++i) {
      const Object& o = house.objects[i];
      if (o.room != last.room || !landmarkWorthy(o)) continue;
      const double d = rectDistance(o.footprint, last.x, last.y);
      if (d <= kStopObjectMaxDistM) e.candidates.push_back({i, d, 0});
    }
    std::stable_sort(e.candidates.begin(), e.candidates.end(),
                     [](const Candidate& p, const Candidate& q) { return p.distM < q.distM; });
    if (e.candidates.size() > 2) e.candidates.resize(2);
    for (const Candidate& c : e.candidates) stopObject[c.object] = true;
    for (const Climb& c : climbs)
      if (c.b == n - 1) e.stopAtStairs = true, e.climbUp = c.up;
    for (const Event& d : an.events) {
      if (d.kind != Kind::kDoor || d.toRoom != last.room) continue;
      double walked = 0;
      for (int32_t k = d.node; k + 1 < n; ++k) walked += hdist(path[k], path[k + 1]);
      if (walked > 1.5) continue;
      for (const Door& door : house.doors) {
        const bool joins = (door.roomA == d.fromRoom && door.roomB == d.toRoom) ||
                           (door.roomA == d.toRoom && door.roomB == d.fromRoom);
        if (joins && std::hypot(door.centerX() - last.x, door.centerY() - last.y) < 1.3)
          e.stopInDoorway = true;
      }
    }
    an.events.push_back(e);
  }
  for (int32_t s = 0; s < n;) {
    int32_t e = s;
    while (e + 1 < n && path[e + 1].room == path[s].room) ++e;
    const int32_t room = path[s].room;
    double lengthM = 0;
    for (int32_t k = s; k < e; ++k) lengthM += hdist(path[k], path[k + 1]);
    if (lengthM >= 2.5 && !roomIs(house, room, "s")) {
      Event mv;
      mv.kind = Kind::kMove;
      mv.node = s;
      mv.toRoom = room;
      an.events.push_back(mv);
    }
    // Segments touching the run, sampled, against each object of the room.
    Event lm;
    lm.kind = Kind::kLandmark;
    lm.toRoom = room;
    int32_t bestNode = -1;
    double bestDist = 1e9;
    for (size_t i = 0; i < house.objects.size(); ++i) {
      const Object& o = house.objects[i];
      if (o.room != room || !landmarkWorthy(o) || stopObject[i]) continue;
      Candidate c{i, 1e9, 0};
      int32_t node = -1;
      for (int32_t k = std::max<int32_t>(s - 1, 0); k <= std::min<int32_t>(e, n - 2); ++k) {
        const PathStep& p = path[k];
        const PathStep& q = path[k + 1];
        for (int t = 0; t <= 10; ++t) {
          const double x = p.x + (q.x - p.x) * t / 10.0, y = p.y + (q.y - p.y) * t / 10.0;
          const double d = rectDistance(o.footprint, x, y);
          if (d < c.distM) {
            c.distM = d;
            node = k;
            const double dx = q.x - p.x, dy = q.y - p.y;
            const double cross =
                dx * (o.footprint.centerY() - y) - dy * (o.footprint.centerX() - x);
            const double len = std::hypot(dx, dy) *
                               std::hypot(o.footprint.centerX() - x, o.footprint.centerY() - y);
            c.side = len < 1e-9 || std::abs(cross) < 0.5 * len ? 0 : (cross > 0 ? -1 : +1);
          }
        }
      }
      if (c.distM <= kLandmarkMaxDistM && node >= 0) {
        lm.candidates.push_back(c);
        if (c.distM < bestDist) bestDist = c.distM, bestNode = node;
      }
    }
    if (!lm.candidates.empty()) {
      std::stable_sort(lm.candidates.begin(), lm.candidates.end(),
                       [](const Candidate& p, const Candidate& q) { return p.distM < q.distM; });
      if (lm.candidates.size() > 3) lm.candidates.resize(3);
      lm.node = std::max(bestNode, s);
      an.events.push_back(lm);
    }
    s = e + 1;
  }

  std::stable_sort(an.events.begin(), an.events.end(), [](const Event& p, const Event& q) {
    if (p.node != q.node) return p.node < q.node;
    return static_cast<int>(p.kind) < static_cast<int>(q.kind);
  });
  return an;
}

// ---- Realisation -------------------------------------------------------------------------

struct Clause {
  std::string text;
  std::vector<int32_t> rooms;
  std::vector<int64_t> objects;
  int priority = 0;   // 0 essential, 1 useful, 2 optional: dropped in this order when too long
  bool turn = false;  // a bare turn: two in a row read badly when comma-joined
};

std::string ordinal(int32_t floor) {
  static const std::vector<std::string> kOrd = {"first",  "second", "third",
                                                "fourth", "fifth",  "sixth"};
  if (floor >= 0 && floor < static_cast<int32_t>(kOrd.size())) return kOrd[floor];
  return std::to_string(floor + 1) + "th";
}

std::string numberWord(int32_t n) {
  static const std::vector<std::string> kNum = {"zero", "one", "two", "three", "four", "five"};
  return n >= 0 && n < static_cast<int32_t>(kNum.size()) ? kNum[n] : std::to_string(n);
}

bool outdoor(const House& house, int32_t room) {
  return roomIs(house, room, "p") || roomIs(house, room, "y") || roomIs(house, room, "x");
}

struct Realiser {
  const House& house;
  const Analysis& an;
  Rng& rng;
  int style;
  std::vector<bool> usedObject;

  std::string the(size_t object) { return "the " + objectNoun(house, house.objects[object]); }

  Clause doorClause(const Event& e) {
    Clause c;
    c.priority = e.firstDoor ? 0 : 1;
    const bool canExit = !roomIs(house, e.fromRoom, "s");
    const bool canEnter = !roomIs(house, e.toRoom, "s");
    const std::string& a = roomName(house, e.fromRoom);
    const std::string& b = roomName(house, e.toRoom);
    if (!canEnter) {  // into a stair room: the climb clause names it when a climb follows
      if (e.climbFollows) return c;
      c.text = pick({"walk to the stairs", "go to the stairs", "head towards the stairs"}, rng);
      c.rooms = {e.toRoom};
      return c;
    }
    const double u = rng.uniform();
    const double pExit = canExit ? (e.firstDoor ? 0.45 : 0.15) : 0.0;
    const double pBoth = canExit ? 0.18 : 0.0;
    const double pPlain = e.viaDoor ? 0.15 : 0.0;
    std::string enter =
        outdoor(house, e.toRoom)
            ? pick({"go out onto the {b}", "step out onto the {b}", "walk out to the {b}"}, rng)
            : pick({"enter the {b}", "walk into the {b}", "go into the {b}", "step into the {b}"},
                   rng);
    if (e.viaDoor && !outdoor(house, e.toRoom) && chance(rng, 0.3))
      enter = pick({"go through the door into the {b}", "walk through the doorway into the {b}",
                    "go through the doorway to the {b}"},
                   rng);
    if (u < pExit) {
      c.text = pick({"exit the {a}", "exit the {a}", "leave the {a}", "walk out of the {a}",
                     "go out of the {a}"},
                    rng);
      c.rooms = {e.fromRoom};
    } else if (u < pExit + pBoth) {
      c.text = pick({"exit the {a} into the {b}", "leave the {a} and enter the {b}",
                     "walk out of the {a} into the {b}"},
                    rng);
      c.rooms = {e.fromRoom, e.toRoom};
    } else if (u < pExit + pBoth + pPlain) {
      c.text = pick({"go through the door", "walk through the doorway", "go through the doorway",
                     "walk through the door"},
                    rng);
    } else {
      c.text = enter;
      c.rooms = {e.toRoom};
    }
    c.text = fill(fill(c.text, "{a}", a), "{b}", b);
    return c;
  }

  Clause turnClause(const Event& e) {
    Clause c;
    c.priority = e.initial && e.turn == Turn::kStraight ? 2 : 0;
    if (e.turn == Turn::kSlightLeft || e.turn == Turn::kSlightRight) c.priority = 1;
    std::string t = turnPhrase(e.turn, rng);
    if (e.afterClimb) {
      const std::string where = e.climbUp ? "top" : "bottom";
      if (chance(rng, 0.5))
        t = "at the " + where + " of the stairs, " + t;
      else
        t += " at the " + where + " of the stairs";
      c.priority = 0;
    }
    c.text = t;
    c.turn = true;
    return c;
  }

  Clause climbClause(const Event& e) {
    Clause c;
    const bool up = e.climbUp;
    if (e.flights > 1) {
      c.text = up ? pick({"go up {n} flights of stairs", "walk up {n} flights of stairs",
                          "take the stairs up {n} floors"},
                         rng)
                  : pick({"go down {n} flights of stairs", "walk down {n} flights of stairs",
                          "take the stairs down {n} floors"},
                         rng);
      c.text = fill(c.text, "{n}", numberWord(e.flights));
    } else {
      c.text = up ? pick({"go up the stairs", "walk up the stairs", "climb the stairs",
                          "head up the stairs", "take the stairs up"},
                         rng)
                  : pick({"go down the stairs", "walk down the stairs", "descend the stairs",
                          "head down the stairs", "take the stairs down"},
                         rng);
    }
    if (house.numFloors > 1 && chance(rng, 0.25))
      c.text += " to the " + ordinal(e.endFloor) + " floor";
    c.rooms = e.stairRooms;
    c.priority = -1;  // never dropped: the floor change is the one thing a follower must know
    return c;
  }

  Clause moveClause(const Event& e, const std::vector<Clause>& sofar) {
    Clause c;
    c.priority = 2;
    const bool named = !sofar.empty() &&
                       std::find(sofar.back().rooms.begin(), sofar.back().rooms.end(), e.toRoom) !=
                           sofar.back().rooms.end();
    if (roomIs(house, e.toRoom, "h")) {
      if (named)
        c.text = pick({"walk down the hall", "continue down the hall", "follow the hall"}, rng);
      else
        c.text = pick({"walk down the hallway", "go down the hallway", "follow the hallway",
                       "walk along the hallway", "continue down the hallway"},
                      rng);
    } else if (named) {
      c.text = pick({"walk straight through", "keep walking", "continue across the room"}, rng);
    } else {
      c.text = pick(
          {"walk through the {r}", "walk across the {r}", "go through the {r}", "cross the {r}"},
          rng);
    }
    if (c.text.find("{r}") != std::string::npos || c.text.find("hallway") != std::string::npos)
      c.rooms = {e.toRoom};
    c.text = fill(c.text, "{r}", roomName(house, e.toRoom));
    return c;
  }

  std::string sidePhrase(int side) {
    return side < 0 ? pick({" on your left", " on the left", " to your left"}, rng)
                    : pick({" on your right", " on the right", " to your right"}, rng);
  }

  // Picks an unused landmark; returns false when there is none.
  bool landmark(const Event& e, Candidate* out) {
    std::vector<Candidate> free;
    for (const Candidate& c : e.candidates)
      if (!usedObject[c.object]) free.push_back(c);
    if (free.empty()) return false;
    *out =
        free[chance(rng, 0.7)
                 ? 0
                 : static_cast<size_t>(rng.uniformInt(0, static_cast<int64_t>(free.size()) - 1))];
    usedObject[out->object] = true;
    return true;
  }

  Clause landmarkClause(const Candidate& c) {
    Clause cl;
    cl.priority = 1;
    const std::string o = the(c.object);
    if (c.side != 0 && chance(rng, 0.45)) {
      cl.text = pick({"walk past {o}", "go past {o}", "pass {o}", "keep {o}"}, rng);
      cl.text = fill(cl.text, "{o}", o) + sidePhrase(c.side);
    } else {
      cl.text = fill(pick({"walk past {o}", "walk past {o}", "go past {o}", "pass {o}",
                           "walk by {o}", "continue past {o}"},
                          rng),
                     "{o}", o);
    }
    cl.objects = {house.objects[c.object].objId};
    return cl;
  }

  Clause stopClause(const Event& e, const std::vector<Clause>& sofar) {
    Clause c;
    bool roomNamed = false;
    for (const Clause& k : sofar)
      roomNamed |= std::find(k.rooms.begin(), k.rooms.end(), e.toRoom) != k.rooms.end();
    const std::string& r = roomName(house, e.toRoom);
    std::vector<Candidate> objs;
    for (const Candidate& k : e.candidates)
      if (!usedObject[k.object]) objs.push_back(k);
    const double u = rng.uniform();
    if (e.stopAtStairs && (objs.empty() || u < 0.7)) {
      c.text = e.climbUp
                   ? pick({"stop at the top of the stairs", "wait at the top of the stairs",
                           "stop once you reach the top of the stairs",
                           "stop when you get to the top of the stairs"},
                          rng)
                   : pick({"stop at the bottom of the stairs", "wait at the bottom of the stairs",
                           "stop once you reach the bottom of the stairs",
                           "stop when you get to the bottom of the stairs"},
                          rng);
      if (roomIs(house, e.toRoom, "s")) c.rooms = {e.toRoom};
      return c;
    }
    if (e.stopInDoorway && !roomIs(house, e.toRoom, "s") && (objs.empty() || u < 0.6)) {
      c.text = pick({"stop in the doorway of the {r}", "wait in the doorway to the {r}",
                     "stop just inside the {r}", "stop once you enter the {r}",
                     "wait just inside the doorway of the {r}"},
                    rng);
      c.text = fill(c.text, "{r}", r);
      c.rooms = {e.toRoom};
      return c;
    }
    if (!objs.empty() && u < 0.85) {
      const Candidate& k = objs[chance(rng, 0.75) ? 0 : objs.size() - 1];
      usedObject[k.object] = true;
      c.text =
          fill(pick({"stop next to {o}", "wait by {o}", "stop in front of {o}", "stand next to {o}",
                     "wait near {o}", "stop at {o}", "stop when you reach {o}", "wait next to {o}"},
                    rng),
               "{o}", the(k.object));
      c.objects = {house.objects[k.object].objId};
      if (!roomIs(house, e.toRoom, "s") && !roomNamed && chance(rng, 0.35)) {
        c.text += " in the " + r;
        c.rooms = {e.toRoom};
      }
      return c;
    }
    if (roomIs(house, e.toRoom, "s")) {
      c.text = pick({"stop on the stairs", "wait by the stairs"}, rng);
    } else {
      c.text = fill(pick({"stop in the {r}", "wait in the {r}", "stop once you are in the {r}",
                          "wait in the middle of the {r}", "stop inside the {r}"},
                         rng),
                    "{r}", r);
    }
    c.rooms = {e.toRoom};
    return c;
  }

  std::vector<Clause> clauses() {
    std::vector<Clause> out;
    const double landmarkProb = style == 0 ? 0.85 : style == 1 ? 0.45 : 0.65;
    const double moveProb = style == 1 ? 0.25 : 0.6;
    const auto& ev = an.events;
    for (size_t i = 0; i < ev.size(); ++i) {
      const Event& e = ev[i];
      switch (e.kind) {
        case Kind::kDoor: {
          // "turn left into the hallway" when the door and a turn share a node.
          if (i + 1 < ev.size() && ev[i + 1].kind == Kind::kTurn && ev[i + 1].node == e.node &&
              ev[i + 1].turn != Turn::kAround && !ev[i + 1].afterClimb &&
              !roomIs(house, e.toRoom, "s") && !outdoor(house, e.toRoom) && chance(rng, 0.35)) {
            Clause c;
            c.text = turnPhrase(ev[i + 1].turn, rng) + " into the " + roomName(house, e.toRoom);
            c.rooms = {e.toRoom};
            c.turn = true;
            out.push_back(c);
            ++i;
            break;
          }
          Clause c = doorClause(e);
          if (!c.text.empty()) out.push_back(c);
          break;
        }
        case Kind::kTurn: {
          if (e.initial && e.turn == Turn::kStraight && chance(rng, 0.4)) break;
          out.push_back(turnClause(e));
          break;
        }
        case Kind::kClimb:
          out.push_back(climbClause(e));
          break;
        case Kind::kMove: {
          if (!chance(rng, moveProb)) break;
          Clause c = moveClause(e, out);
          // "walk down the hallway past the table" when a landmark follows in the same room.
          if (i + 1 < ev.size() && ev[i + 1].kind == Kind::kLandmark &&
              ev[i + 1].toRoom == e.toRoom && chance(rng, 0.5)) {
            Candidate k;
            if (landmark(ev[i + 1], &k)) {
              c.text += " past " + the(k.object);
              c.objects = {house.objects[k.object].objId};
              c.priority = 1;
              ++i;
            }
          }
          out.push_back(c);
          break;
        }
        case Kind::kLandmark: {
          if (!chance(rng, landmarkProb)) break;
          Candidate k;
          if (landmark(e, &k)) out.push_back(landmarkClause(k));
          break;
        }
        case Kind::kStop:
          break;  // realised last, after every landmark had its pick
      }
    }
    for (const Event& e : ev)
      if (e.kind == Kind::kStop) out.push_back(stopClause(e, out));
    return out;
  }
};

int clauseWords(const std::vector<Clause>& cs) {
  int words = 0;
  for (const Clause& c : cs) words += wordCount(c.text) + 1;  // +1 for a joining word
  return words;
}

// Drops clauses, least important first and from the middle of the path: optional and useful
// ones until the text fits `budgetWords`, essential ones (turns, doors) only beyond
// kMaxWords, climbs never.
void fitLength(std::vector<Clause>& cs, int budgetWords, int essentialLimitWords) {
  for (int priority = 2; priority >= 0; --priority) {
    const int limit = priority > 0 ? budgetWords : essentialLimitWords;
    while (clauseWords(cs) > limit) {
      // The first and the last (stop) clause stay.
      int best = -1;
      double bestScore = 1e9;
      const double mid = 0.5 * static_cast<double>(cs.size() - 1);
      for (size_t k = 1; k + 1 < cs.size(); ++k) {
        if (cs[k].priority != priority) continue;
        const double score = std::abs(static_cast<double>(k) - mid);
        if (score < bestScore) bestScore = score, best = static_cast<int>(k);
      }
      if (best < 0) break;
      cs.erase(cs.begin() + best);
    }
  }
}

std::string capitalise(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

std::string assemble(const std::vector<Clause>& cs, double mergeProb, Rng& rng) {
  std::vector<std::string> sentences;
  std::string cur;
  int inSentence = 0;
  bool usedAnd = false;
  const Clause* prev = nullptr;
  for (const Clause& c : cs) {
    // "turn right, turn left" and "climb the stairs, at the top ..." read badly: no bare comma.
    const bool noComma = (prev && prev->turn && c.turn) || c.text.rfind("at the ", 0) == 0;
    prev = &c;
    if (!cur.empty() && inSentence < 3 && chance(rng, mergeProb)) {
      const double u = rng.uniform();
      std::string joint;
      if (!usedAnd && u < 0.5) {
        joint = " and ";
        usedAnd = true;
      } else if (u < 0.75) {
        joint = ", then ";
      } else if (u < 0.85) {
        joint = " then ";
      } else {
        joint = noComma ? ", and then " : ", ";
      }
      if (noComma && joint == " then ") joint = ", then ";
      cur += joint + c.text;
      ++inSentence;
    } else {
      if (!cur.empty()) sentences.push_back(cur);
      cur = c.text;
      inSentence = 1;
      usedAnd = false;
    }
  }
  if (!cur.empty()) sentences.push_back(cur);
  std::string text;
  for (size_t k = 0; k < sentences.size(); ++k) {
    text += capitalise(sentences[k]);
    if (k + 1 < sentences.size()) text += ". ";
  }
  return text;
}

template <typename T>
void appendUnique(std::vector<T>& to, const std::vector<T>& from) {
  for (const T& v : from)
    if (std::find(to.begin(), to.end(), v) == to.end()) to.push_back(v);
}

const std::vector<std::string>& padSentences() {
  static const std::vector<std::string> kPad = {"Wait there",
                                                "Stay there until further notice",
                                                "That is where you should stop",
                                                "You have reached your destination",
                                                "Do not go any further",
                                                "Wait there for a moment"};
  return kPad;
}

Instruction realise(const House& house, const Analysis& an, int style, Rng& rng) {
  Realiser r{house, an, rng, style, std::vector<bool>(house.objects.size(), false)};
  std::vector<Clause> cs = r.clauses();
  // Annotators write ~29 words on average and rarely over 50: a per-instruction budget.
  int budget = static_cast<int>(style == 1 ? rng.uniformInt(28, 46) : rng.uniformInt(34, 54));
  const double mergeProb = style == 0 ? 0.5 : style == 1 ? 0.7 : 0.4;
  int essentialLimit = kMaxWords - 2;
  Instruction ins;
  for (;;) {
    fitLength(cs, budget, essentialLimit);
    ins.text = assemble(cs, mergeProb, rng);
    // Joining words are estimated by fitLength; recount and tighten in the rare overflow.
    if (wordCount(ins.text) <= kMaxWords || essentialLimit < 10) break;
    budget -= 4;
    essentialLimit -= 4;
  }
  // Very short paths: add the closing remarks annotators write ("Wait there.").
  std::vector<std::string> pads = padSentences();
  while (wordCount(ins.text) < kMinWords && !pads.empty()) {
    const size_t k = static_cast<size_t>(rng.uniformInt(0, static_cast<int64_t>(pads.size()) - 1));
    ins.text += ". " + pads[k];
    pads.erase(pads.begin() + static_cast<std::ptrdiff_t>(k));
  }
  const double u = rng.uniform();
  if (u < 0.05) ins.text = lower(ins.text);
  if (rng.uniform() >= 0.04) ins.text += ".";
  for (const Clause& c : cs) {
    appendUnique(ins.mentionedRooms, c.rooms);
    appendUnique(ins.mentionedObjects, c.objects);
  }
  return ins;
}

// ---- REVERIE ----------------------------------------------------------------------------

struct TaskRule {
  std::vector<std::string> keys;  // nouns (head word or whole phrase) or mpcat40 categories
  std::vector<std::string> tasks;
};

const std::vector<TaskRule>& taskRules() {
  static const std::vector<TaskRule> kRules = {
      {{"washing machine", "washer", "dryer"}, {"start {o}", "empty {o}", "load {o}"}},
      {{"chest of drawers", "chest_of_drawers", "dresser", "drawer", "wardrobe", "cabinet",
        "cupboard"},
       {"open {o}", "close {o}", "dust {o}", "wipe down {o}"}},
      {{"pillow", "cushion"}, {"fluff {o}", "bring me {o}", "straighten {o}", "pick up {o}"}},
      {{"lamp", "light", "lighting", "chandelier"},
       {"turn off {o}", "turn on {o}", "switch off {o}", "switch on {o}"}},
      {{"plant", "flower", "flowers"}, {"water {o}", "bring me {o}", "move {o}"}},
      {{"sink"}, {"clean {o}", "wash {o}", "wipe down {o}", "scrub {o}"}},
      {{"toilet"}, {"flush {o}", "clean {o}", "scrub {o}"}},
      {{"bed"}, {"make {o}", "straighten the sheets on {o}", "change the sheets on {o}"}},
      {{"fridge", "refrigerator"},
       {"open {o}", "bring me a drink from {o}", "clean out {o}", "close {o}"}},
      {{"oven", "stove", "microwave"}, {"turn off {o}", "clean {o}", "turn on {o}"}},
      {{"tv", "television", "monitor", "tv_monitor"}, {"turn off {o}", "turn on {o}", "dust {o}"}},
      {{"picture", "painting", "photo", "poster"}, {"straighten {o}", "dust {o}", "take down {o}"}},
      {{"mirror"}, {"clean {o}", "wipe {o}", "polish {o}"}},
      {{"window"}, {"open {o}", "close {o}", "clean {o}"}},
      {{"curtain", "curtains"}, {"open {o}", "close {o}", "pull back {o}"}},
      {{"blinds"}, {"open {o}", "close {o}"}},
      {{"door"}, {"close {o}", "open {o}"}},
      {{"table", "counter", "countertop", "desk"},
       {"clean {o}", "wipe down {o}", "clear off {o}", "dust {o}"}},
      {{"chair", "stool", "armchair"}, {"push in {o}", "bring me {o}", "move {o}", "pull out {o}"}},
      {{"sofa", "couch", "seating", "bench"}, {"vacuum {o}", "clean {o}", "sit on {o}"}},
      {{"towel"}, {"bring me {o}", "fold {o}", "replace {o}", "hang up {o}"}},
      {{"shelf", "shelving", "bookshelf", "bookcase"}, {"dust {o}", "organize {o}", "clean {o}"}},
      {{"bathtub", "tub"}, {"clean {o}", "fill {o}", "scrub {o}"}},
      {{"shower"}, {"clean {o}", "turn on {o}", "scrub {o}"}},
      {{"fireplace"}, {"clean {o}", "light {o}"}},
      {{"clothes"}, {"fold {o}", "bring me {o}", "wash {o}"}},
      {{"vase"}, {"bring me {o}", "move {o}", "dust {o}"}},
      {{"gym_equipment"}, {"wipe down {o}", "use {o}"}},
  };
  return kRules;
}

const std::vector<std::string>& tasksFor(const std::string& noun, const std::string& category) {
  static const std::vector<std::string> kDefault = {"bring me {o}", "find {o}", "clean {o}",
                                                    "pick up {o}", "go to {o}"};
  const std::vector<std::string> words = splitWords(noun);
  // Multi-word keys, then the head noun (the last word), then any word, then the category.
  for (const TaskRule& rule : taskRules())
    for (const std::string& key : rule.keys)
      if (key.find(' ') != std::string::npos && hasPhrase(words, splitWords(key)))
        return rule.tasks;
  for (size_t w = words.size(); w-- > 0;)
    for (const TaskRule& rule : taskRules())
      for (const std::string& key : rule.keys)
        if (key == words[w]) return rule.tasks;
  for (const TaskRule& rule : taskRules())
    for (const std::string& key : rule.keys)
      if (key == category) return rule.tasks;
  return kDefault;
}

std::string floorPhrase(const House& house, int32_t floor, Rng& rng) {
  std::vector<std::string> options = {" on level " + std::to_string(floor + 1),
                                      " on the " + ordinal(floor) + " floor",
                                      " on the " + ordinal(floor) + " level"};
  if (house.numFloors == 2) options.push_back(floor == 1 ? " upstairs" : " downstairs");
  if (floor == 0) options.push_back(" on the ground floor");
  return pick(options, rng);
}

std::string floorAdjective(const House& house, int32_t floor, Rng& rng) {
  std::vector<std::string> options = {"level " + std::to_string(floor + 1),
                                      ordinal(floor) + " floor"};
  if (house.numFloors == 2) options.push_back(floor == 1 ? "upstairs" : "downstairs");
  return pick(options, rng);
}

}  // namespace

std::string objectNoun(const House& house, const Object& object) {
  checkRoom(house, object.room, "objectNoun: object " + std::to_string(object.objId));
  std::string raw = object.name.empty() ? object.category : object.name;
  for (char& c : raw)
    if (c == '#' || c == '_') c = ' ';
  std::vector<std::string> words = splitWords(lower(raw));
  if (words.empty()) {
    std::string cat = object.category;
    for (char& c : cat)
      if (c == '_') c = ' ';
    words = splitWords(lower(cat));
  }
  if (words.empty()) return "object";
  const std::string& own = roomName(house, object.room);
  // Room words inside raw object names, every region name but the generic "room" (z).
  for (const std::string& code : roomTypeCodes()) {
    if (code == "z") continue;
    const std::string& name = roomTypeName(code);
    if (name == own) continue;
    const std::vector<std::string> phrase = splitWords(name);
    size_t at = 0;
    while (hasPhrase(words, phrase, &at) && words.size() > phrase.size())
      words.erase(words.begin() + static_cast<std::ptrdiff_t>(at),
                  words.begin() + static_cast<std::ptrdiff_t>(at + phrase.size()));
  }
  return joinWords(words);
}

std::vector<Instruction> describePath(const House& house, const std::vector<PathStep>& path,
                                      double startHeadingRad, int32_t count, Rng& rng) {
  WINNAV_CHECK(path.size() >= 2, "describePath: a path needs at least 2 steps, got ", path.size());
  WINNAV_CHECK(count >= 0, "describePath: count must be >= 0, got ", count);
  WINNAV_CHECK(std::isfinite(startHeadingRad), "describePath: start heading is not finite");
  for (size_t i = 0; i < path.size(); ++i) {
    const PathStep& p = path[i];
    checkRoom(house, p.room, "describePath: step " + std::to_string(i));
    WINNAV_CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z),
                 "describePath: step ", i, ": coordinates are not finite");
  }
  const Analysis an = analyse(house, path, startHeadingRad);
  std::vector<Instruction> out;
  for (int32_t k = 0; k < count; ++k) {
    Instruction ins;
    for (int attempt = 0; attempt < 12; ++attempt) {
      ins = realise(house, an, (k + attempt) % 3, rng);
      const bool repeat = std::any_of(out.begin(), out.end(), [&](const Instruction& o) {
        return lower(o.text) == lower(ins.text);
      });
      if (!repeat) break;
      if (attempt == 11) {  // tiny paths can exhaust the phrasings: close differently
        ins.text += " " + padSentences()[static_cast<size_t>(k) % padSentences().size()] + ".";
      }
    }
    out.push_back(std::move(ins));
  }
  return out;
}

Instruction describeRemoteObject(const House& house, const Object& goal, Rng& rng) {
  checkRoom(house, goal.room, "describeRemoteObject: goal object " + std::to_string(goal.objId));
  const Room& room = house.rooms[static_cast<size_t>(goal.room)];
  const std::string& roomWord = roomTypeName(room.type);
  const std::string noun = objectNoun(house, goal);
  Instruction ins;
  ins.mentionedRooms = {goal.room};
  ins.mentionedObjects = {goal.objId};

  // "the pillow on the bed", "the lamp next to the bed": one nearby object of the same room.
  std::string objectPhrase = "the " + noun;
  if (chance(rng, 0.35)) {
    const Object* best = nullptr;
    double bestDist = 1.0;
    for (const Object& o : house.objects) {
      if (o.objId == goal.objId || o.room != goal.room || !landmarkWorthy(o)) continue;
      if (objectNoun(house, o) == noun) continue;
      const double d = rectRectDistance(o.footprint, goal.footprint);
      if (d <= bestDist) bestDist = d, best = &o;
    }
    if (best) {
      const bool onTop = bestDist == 0 && goal.z0 >= best->z1 - 0.05;
      const std::string rel = onTop ? " on " : pick({" next to ", " near ", " by "}, rng);
      objectPhrase += rel + "the " + objectNoun(house, *best);
      ins.mentionedObjects.push_back(best->objId);
    }
  }
  const std::string task = fill(pick(tasksFor(noun, goal.category), rng), "{o}", objectPhrase);
  const bool multi = house.numFloors > 1;
  const double u = rng.uniform();
  std::string text;
  if (u < 0.55) {
    const std::string go = pick({"go to", "go to", "go to", "head to", "proceed to", "go into",
                                 "walk into", "travel to", "please go to"},
                                rng);
    if (multi && chance(rng, 0.3))
      text =
          go + " the " + floorAdjective(house, room.floor, rng) + " " + roomWord + " and " + task;
    else
      text = go + " the " + roomWord + (multi ? floorPhrase(house, room.floor, rng) : "") +
             " and " + task;
  } else {
    const bool fetch = task.rfind("bring me", 0) == 0;
    text = task + (fetch && chance(rng, 0.6) ? " from the " : " in the ") + roomWord +
           (multi ? floorPhrase(house, room.floor, rng) : "");
  }
  text = capitalise(text);
  if (chance(rng, 0.05)) text = lower(text);
  if (chance(rng, 0.1)) text += ".";
  ins.text = text;
  return ins;
}

std::vector<PathStep> joinSameTypeRooms(const House& house, std::vector<PathStep> steps) {
  const auto valid = [&](int32_t room) { return room >= 0 && room < static_cast<int32_t>(house.rooms.size()); };
  for (size_t k = 1; k < steps.size(); ++k) {
    if (!valid(steps[k - 1].room) || !valid(steps[k].room)) continue;  // describePath names the bad id
    const Room& previous = house.rooms[static_cast<size_t>(steps[k - 1].room)];
    const Room& room = house.rooms[static_cast<size_t>(steps[k].room)];
    if (previous.type == room.type && previous.floor == room.floor) steps[k].room = steps[k - 1].room;
  }
  return steps;
}

}  // namespace winnav::world
