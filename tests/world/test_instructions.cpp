// Instruction generator: exact checks on a small hand-built two-floor house.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <deque>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "winnav/core/Angles.h"
#include "winnav/core/Error.h"
#include "winnav/core/Rng.h"
#include "winnav/world/HouseGenerator.h"
#include "winnav/world/Instructions.h"

namespace winnav::world {
namespace {

Object makeObject(int64_t id, const std::string& category, const std::string& name, int32_t room,
                  int32_t floor, Rect r, double z1) {
  Object o;
  o.objId = id;
  o.category = category;
  o.name = name;
  o.room = room;
  o.floor = floor;
  o.footprint = r;
  o.z0 = 0;
  o.z1 = z1;
  return o;
}

Room makeRoom(int32_t id, const std::string& type, int32_t floor, Rect r) {
  Room room;
  room.id = id;
  room.type = type;
  room.floor = floor;
  room.rect = r;
  return room;
}

Door makeDoor(int32_t id, int32_t a, int32_t b, int32_t floor, double x0, double y0, double x1,
              double y1) {
  Door d;
  d.id = id;
  d.roomA = a;
  d.roomB = b;
  d.floor = floor;
  d.x0 = x0;
  d.y0 = y0;
  d.x1 = x1;
  d.y1 = y1;
  return d;
}

// Floor 0: bedroom (0) | hallway (1) | kitchen (2) / bathroom (3), stairs (4) north of the
// hallway. Floor 1: stairs (5), hallway (6), office (7). Stairs rise towards +y.
House testHouse() {
  House h;
  h.scan = "test0000";
  h.numFloors = 2;
  h.floorHeightM = 3.0;
  h.rooms = {makeRoom(0, "b", 0, {0, 0, 4, 4}),  makeRoom(1, "h", 0, {4, 0, 6, 8}),
             makeRoom(2, "k", 0, {6, 0, 10, 4}), makeRoom(3, "a", 0, {6, 4, 10, 8}),
             makeRoom(4, "s", 0, {4, 8, 6, 12}), makeRoom(5, "s", 1, {4, 8, 6, 12}),
             makeRoom(6, "h", 1, {4, 0, 6, 8}),  makeRoom(7, "o", 1, {0, 0, 4, 4})};
  h.doors = {makeDoor(0, 0, 1, 0, 4, 1, 4, 2),     makeDoor(1, 1, 2, 0, 6, 1, 6, 2),
             makeDoor(2, 1, 3, 0, 6, 5, 6, 6),     makeDoor(3, 1, 4, 0, 4.5, 8, 5.5, 8),
             makeDoor(4, 6, 5, 1, 4.5, 8, 5.5, 8), makeDoor(5, 7, 6, 1, 4, 1, 4, 2)};
  h.objects = {makeObject(10, "bed", "bed", 0, 0, {0.5, 2.5, 2.5, 4.0}, 0.6),
               makeObject(11, "lighting", "lamp", 0, 0, {3.3, 3.3, 3.7, 3.7}, 1.5),
               makeObject(12, "cushion", "pillow", 0, 0, {0.8, 3.4, 1.4, 3.9}, 0.7),
               makeObject(20, "appliances", "fridge", 2, 0, {9.2, 0.2, 9.9, 0.9}, 1.8),
               makeObject(21, "table", "table", 2, 0, {7.5, 1.5, 8.5, 2.5}, 0.8),
               makeObject(30, "sink", "sink", 3, 0, {9.3, 7.3, 9.9, 7.9}, 0.9),
               makeObject(31, "toilet", "toilet", 3, 0, {6.2, 7.3, 6.8, 7.9}, 0.5),
               makeObject(40, "table", "desk", 7, 1, {0.3, 0.3, 1.8, 1.0}, 0.8),
               makeObject(41, "chair", "chair", 7, 1, {1.0, 1.2, 1.5, 1.7}, 0.9),
               makeObject(42, "plant", "plant", 7, 1, {3.4, 3.4, 3.8, 3.8}, 1.0),
               makeObject(60, "picture", "picture", 6, 1, {5.9, 3.5, 6.0, 4.5}, 1.8)};
  h.stairs = {Stairs{4, 5, {4.2, 8.5, 5.8, 11.5}, false}};
  return h;
}

constexpr double kEye = 1.5;

PathStep at(double x, double y, int32_t room, int32_t floor = 0) {
  return {x, y, floor * 3.0 + kEye, room};
}

// Bedroom → hallway → kitchen, ending at the fridge.
std::vector<PathStep> toKitchen() {
  return {at(2, 1.5, 0),   at(3.5, 1.5, 0), at(4.6, 1.5, 1), at(5.4, 1.5, 1),
          at(6.6, 1.5, 2), at(8, 1.0, 2),   at(9, 0.6, 2)};
}

// Bedroom → hallway → stairs → second floor hallway → office, by the plant.
std::vector<PathStep> upstairs() {
  return {at(2, 1.5, 0),    at(3.5, 1.5, 0),  at(4.8, 1.5, 1),    at(5, 4, 1),
          at(5, 7.5, 1),    at(5, 8.6, 4),    at(5, 11.2, 5, 1),  at(5, 8.5, 5, 1),
          at(5, 6.0, 6, 1), at(5, 1.5, 6, 1), at(3.5, 1.5, 7, 1), at(3, 3, 7, 1)};
}

// The reverse of upstairs(): office → down → bedroom.
std::vector<PathStep> downstairs() {
  std::vector<PathStep> p = upstairs();
  std::reverse(p.begin(), p.end());
  return p;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Words of `s`, lower case, punctuation dropped.
std::vector<std::string> words(const std::string& s) {
  std::string t;
  for (char c : lower(s)) t += std::isalnum(static_cast<unsigned char>(c)) ? c : ' ';
  std::vector<std::string> out;
  std::istringstream in(t);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

bool hasPhrase(const std::string& text, const std::string& phrase) {
  const std::vector<std::string> w = words(text), p = words(phrase);
  if (p.empty() || p.size() > w.size()) return false;
  for (size_t i = 0; i + p.size() <= w.size(); ++i)
    if (std::equal(p.begin(), p.end(), w.begin() + static_cast<std::ptrdiff_t>(i))) return true;
  return false;
}

int wordCount(const std::string& s) {
  std::istringstream in(s);
  int n = 0;
  for (std::string w; in >> w;) ++n;
  return n;
}

const Object& objectById(const House& h, int64_t id) {
  for (const Object& o : h.objects)
    if (o.objId == id) return o;
  throw std::runtime_error("no object " + std::to_string(id));
}

// Every mention is on the path and named in the text; no room off the path is named.
void expectHonest(const House& h, const std::vector<PathStep>& path, const Instruction& ins) {
  std::set<int32_t> pathRooms;
  std::set<std::string> pathNames;
  for (const PathStep& p : path) {
    pathRooms.insert(p.room);
    pathNames.insert(roomTypeName(h.rooms[static_cast<size_t>(p.room)].type));
  }
  for (int32_t r : ins.mentionedRooms) {
    EXPECT_TRUE(pathRooms.count(r)) << "room " << r << " is not on the path: " << ins.text;
    EXPECT_TRUE(hasPhrase(ins.text, roomTypeName(h.rooms[static_cast<size_t>(r)].type)))
        << "room " << r << " listed but not named: " << ins.text;
  }
  for (int64_t id : ins.mentionedObjects) {
    const Object& o = objectById(h, id);
    EXPECT_TRUE(pathRooms.count(o.room)) << "object " << id << " off the path: " << ins.text;
    EXPECT_TRUE(hasPhrase(ins.text, objectNoun(h, o)))
        << "object " << id << " listed but not named: " << ins.text;
  }
  for (const Room& r : h.rooms) {
    const std::string& name = roomTypeName(r.type);
    // "room" is also the generic word ("laundry room", "continue across the room").
    if (pathNames.count(name) || name == "room") continue;
    // "the toilet" (an object in a path bathroom) does not name a toilet room elsewhere.
    bool objectWord = false;
    for (int64_t id : ins.mentionedObjects)
      objectWord |= hasPhrase(objectNoun(h, objectById(h, id)), name);
    if (objectWord) continue;
    EXPECT_FALSE(hasPhrase(ins.text, name)) << "names '" << name << "' off the path: " << ins.text;
  }
  // The reverse: every object noun in the text belongs to a listed object.
  std::set<std::string> listedNouns;
  for (int64_t id : ins.mentionedObjects) listedNouns.insert(objectNoun(h, objectById(h, id)));
  for (const Object& o : h.objects) {
    const std::string noun = objectNoun(h, o);
    // Door leaves and stair objects share their word with "go through the door", "the stairs".
    if (noun == "door" || noun == "stairs" || !hasPhrase(ins.text, noun)) continue;
    bool listed = listedNouns.count(noun) > 0;
    for (int32_t r : ins.mentionedRooms)  // "the tv room", "exit the toilet"
      listed |= hasPhrase(roomTypeName(h.rooms[static_cast<size_t>(r)].type), noun);
    for (const std::string& l : listedNouns) listed |= hasPhrase(l, noun);  // "coffee table"
    EXPECT_TRUE(listed) << "names '" << noun << "' without listing it: " << ins.text;
  }
}

TEST(Instructions, DeterministicInSeed) {
  const House h = testHouse();
  for (uint64_t seed : {1u, 2u, 77u}) {
    Rng a(seed), b(seed);
    const auto x = describePath(h, upstairs(), 0.0, 3, a);
    const auto y = describePath(h, upstairs(), 0.0, 3, b);
    ASSERT_EQ(x.size(), 3u);
    ASSERT_EQ(y.size(), 3u);
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(x[k].text, y[k].text);
      EXPECT_EQ(x[k].mentionedRooms, y[k].mentionedRooms);
      EXPECT_EQ(x[k].mentionedObjects, y[k].mentionedObjects);
    }
    Rng c(seed), d(seed);
    EXPECT_EQ(describeRemoteObject(h, h.objects[0], c).text,
              describeRemoteObject(h, h.objects[0], d).text);
  }
}

TEST(Instructions, ThreeInstructionsOfAPathDiffer) {
  const House h = testHouse();
  const std::vector<std::vector<PathStep>> paths = {
      toKitchen(), upstairs(), downstairs(), {at(2, 1, 0), at(2, 2, 0)}};
  for (const auto& path : paths) {
    for (uint64_t seed = 0; seed < 20; ++seed) {
      Rng rng(seed);
      const auto ins = describePath(h, path, 0.0, 3, rng);
      ASSERT_EQ(ins.size(), 3u);
      EXPECT_NE(ins[0].text, ins[1].text);
      EXPECT_NE(ins[0].text, ins[2].text);
      EXPECT_NE(ins[1].text, ins[2].text);
    }
  }
}

TEST(Instructions, MentionsAreOnThePathAndInTheText) {
  const House h = testHouse();
  const std::vector<std::vector<PathStep>> paths = {
      toKitchen(),
      upstairs(),
      downstairs(),
      {at(2, 1, 0), at(2, 2.2, 0)},
      {at(5, 1, 1), at(5, 6, 1), at(5, 7.8, 1)},
      {at(9.5, 1, 2), at(7, 1.5, 2), at(5, 1.5, 1), at(5, 5.5, 1), at(7, 5.5, 3), at(9, 7, 3)}};
  int rooms = 0, objects = 0;
  for (const auto& path : paths) {
    for (uint64_t seed = 0; seed < 40; ++seed) {
      Rng rng(seed);
      for (const Instruction& ins : describePath(h, path, 1.0, 3, rng)) {
        expectHonest(h, path, ins);
        rooms += static_cast<int>(ins.mentionedRooms.size());
        objects += static_cast<int>(ins.mentionedObjects.size());
      }
    }
  }
  // The generator does name things (this is not vacuous).
  EXPECT_GT(rooms, 500);
  EXPECT_GT(objects, 300);
}

TEST(Instructions, StopObjectIsNearTheEnd) {
  // Ending by the fridge, most instructions say where to stop with the fridge.
  const House h = testHouse();
  int fridge = 0;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    Rng rng(seed);
    for (const Instruction& ins : describePath(h, toKitchen(), 0.0, 3, rng))
      fridge += hasPhrase(ins.text, "fridge");
  }
  EXPECT_GT(fridge, 45);
}

TEST(Instructions, FloorChangeMentionsStairs) {
  const House h = testHouse();
  for (uint64_t seed = 0; seed < 20; ++seed) {
    Rng rng(seed);
    for (const Instruction& ins : describePath(h, upstairs(), 0.0, 3, rng)) {
      EXPECT_TRUE(hasPhrase(ins.text, "stairs")) << ins.text;
      EXPECT_TRUE(hasPhrase(ins.text, "up") || hasPhrase(ins.text, "climb")) << ins.text;
    }
    for (const Instruction& ins : describePath(h, downstairs(), 0.0, 3, rng)) {
      EXPECT_TRUE(hasPhrase(ins.text, "stairs")) << ins.text;
      EXPECT_TRUE(hasPhrase(ins.text, "down") || hasPhrase(ins.text, "descend")) << ins.text;
      EXPECT_FALSE(hasPhrase(ins.text, "up the stairs")) << ins.text;
    }
    // Same floor: no stairs at all.
    for (const Instruction& ins : describePath(h, toKitchen(), 0.0, 3, rng))
      EXPECT_FALSE(hasPhrase(ins.text, "stairs")) << ins.text;
  }
}

// One empty living room: only the turn can say left or right.
House emptyRoom() {
  House h;
  h.scan = "empty";
  h.rooms = {makeRoom(0, "l", 0, {-10, -10, 10, 10})};
  return h;
}

TEST(Instructions, TurnsFollowTheGeometry) {
  const House h = emptyRoom();
  // Facing +y (heading 0), walk 4 m north, then 4 m west: a left turn.
  const std::vector<PathStep> left = {{0, 0, kEye, 0}, {0, 4, kEye, 0}, {-4, 4, kEye, 0}};
  const std::vector<PathStep> right = {{0, 0, kEye, 0}, {0, 4, kEye, 0}, {4, 4, kEye, 0}};
  for (uint64_t seed = 0; seed < 30; ++seed) {
    Rng rng(seed);
    for (const Instruction& ins : describePath(h, left, 0.0, 3, rng)) {
      EXPECT_TRUE(hasPhrase(ins.text, "left")) << ins.text;
      EXPECT_FALSE(hasPhrase(ins.text, "right")) << ins.text;
      EXPECT_FALSE(hasPhrase(ins.text, "around")) << ins.text;
    }
    for (const Instruction& ins : describePath(h, right, 0.0, 3, rng)) {
      EXPECT_TRUE(hasPhrase(ins.text, "right")) << ins.text;
      EXPECT_FALSE(hasPhrase(ins.text, "left")) << ins.text;
    }
    // Facing south (heading π) the first leg is behind: turn around, then the same left turn.
    for (const Instruction& ins : describePath(h, left, kPi, 3, rng)) {
      EXPECT_TRUE(hasPhrase(ins.text, "around") || hasPhrase(ins.text, "opposite")) << ins.text;
      EXPECT_TRUE(hasPhrase(ins.text, "left")) << ins.text;
    }
    // Facing east (heading π/2), north is to the left: the initial turn says left too.
    for (const Instruction& ins :
         describePath(h, {{0, 0, kEye, 0}, {0, 4, kEye, 0}}, 0.5 * kPi, 3, rng)) {
      EXPECT_TRUE(hasPhrase(ins.text, "left")) << ins.text;
      EXPECT_FALSE(hasPhrase(ins.text, "right")) << ins.text;
    }
  }
}

TEST(Instructions, WordCountsInRange) {
  const House h = testHouse();
  // A long wandering path through every floor-0 room and up, to test the upper bound.
  std::vector<PathStep> longPath = {at(2, 1.5, 0), at(3, 3, 0),   at(3.5, 1.5, 0), at(5, 1.5, 1),
                                    at(7, 1.5, 2), at(8, 3, 2),   at(7, 1.5, 2),   at(5, 1.5, 1),
                                    at(5, 5.5, 1), at(7, 5.5, 3), at(9, 7, 3),     at(7, 5.5, 3),
                                    at(5, 5.5, 1)};
  for (const PathStep& p : upstairs()) longPath.push_back(p);
  longPath.erase(longPath.begin() + 13, longPath.begin() + 16);  // rejoin at the hallway
  const std::vector<std::vector<PathStep>> paths = {
      toKitchen(), upstairs(), downstairs(), longPath, {at(2, 1, 0), at(2, 1.5, 0)}};
  double total = 0;
  int n = 0;
  for (const auto& path : paths) {
    for (uint64_t seed = 0; seed < 50; ++seed) {
      Rng rng(seed);
      for (const Instruction& ins : describePath(h, path, 0.3, 3, rng)) {
        const int w = wordCount(ins.text);
        EXPECT_GE(w, 15) << ins.text;
        EXPECT_LE(w, 60) << ins.text;
        total += w;
        ++n;
      }
    }
  }
  const double mean = total / n;
  EXPECT_GT(mean, 18);
  EXPECT_LT(mean, 45);
}

TEST(Instructions, ReadsLikeData) {
  // Capitalised sentences, usually a final period; some "and"/"then" merges.
  const House h = testHouse();
  int capital = 0, period = 0, merged = 0, total = 0;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    Rng rng(seed);
    for (const Instruction& ins : describePath(h, upstairs(), 0.0, 3, rng)) {
      ++total;
      capital += std::isupper(static_cast<unsigned char>(ins.text[0])) ? 1 : 0;
      period += ins.text.back() == '.';
      merged += hasPhrase(ins.text, "and") || hasPhrase(ins.text, "then");
      EXPECT_EQ(ins.text.find("  "), std::string::npos) << ins.text;
      EXPECT_EQ(ins.text.find(".."), std::string::npos) << ins.text;
      EXPECT_EQ(ins.text.find('{'), std::string::npos) << ins.text;
    }
  }
  EXPECT_GT(capital, total * 85 / 100);
  EXPECT_LT(capital, total);  // occasional all-lower-case, like real data
  EXPECT_GT(period, total * 85 / 100);
  EXPECT_GT(merged, total / 2);
}

TEST(Instructions, ObjectNounReadsTheRawName) {
  House h = testHouse();
  Object o = makeObject(99, "table", "coffee#table", 0, 0, {1, 1, 2, 2}, 0.5);
  EXPECT_EQ(objectNoun(h, o), "coffee table");
  o.name = "bathroom#cabinet";  // in the bedroom: the bathroom must not be named
  EXPECT_EQ(objectNoun(h, o), "cabinet");
  o.room = 3;
  EXPECT_EQ(objectNoun(h, o), "bathroom cabinet");
  o.name = "";
  o.category = "chest_of_drawers";
  EXPECT_EQ(objectNoun(h, o), "chest of drawers");
  o.room = 42;
  EXPECT_THROW(objectNoun(h, o), Error);
}

TEST(Instructions, RemoteObjectNamesGoalRoomAndFloor) {
  const House h = testHouse();
  std::set<std::string> texts;
  for (const Object& goal : h.objects) {
    const Room& room = h.rooms[static_cast<size_t>(goal.room)];
    for (uint64_t seed = 0; seed < 20; ++seed) {
      Rng rng(seed);
      const Instruction ins = describeRemoteObject(h, goal, rng);
      texts.insert(ins.text);
      EXPECT_TRUE(hasPhrase(ins.text, goal.name) || hasPhrase(ins.text, goal.category)) << ins.text;
      EXPECT_TRUE(hasPhrase(ins.text, roomTypeName(room.type))) << ins.text;
      // Two floors: the floor is named.
      const bool floorNamed = hasPhrase(ins.text, "level " + std::to_string(room.floor + 1)) ||
                              hasPhrase(ins.text, room.floor == 0 ? "first" : "second") ||
                              hasPhrase(ins.text, room.floor == 0 ? "downstairs" : "upstairs") ||
                              (room.floor == 0 && hasPhrase(ins.text, "ground floor"));
      EXPECT_TRUE(floorNamed) << ins.text;
      ASSERT_FALSE(ins.mentionedRooms.empty());
      EXPECT_EQ(ins.mentionedRooms[0], goal.room);
      ASSERT_FALSE(ins.mentionedObjects.empty());
      EXPECT_EQ(ins.mentionedObjects[0], goal.objId);
      for (int64_t id : ins.mentionedObjects) {
        EXPECT_EQ(objectById(h, id).room, goal.room) << ins.text;
        EXPECT_TRUE(hasPhrase(ins.text, objectNoun(h, objectById(h, id)))) << ins.text;
      }
      const int w = wordCount(ins.text);
      EXPECT_GE(w, 5) << ins.text;
      EXPECT_LE(w, 30) << ins.text;
    }
  }
  EXPECT_GT(texts.size(), 100u);  // varied
  // Task verbs fit the object.
  bool water = false, clean = false;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    Rng rng(seed);
    water |= hasPhrase(describeRemoteObject(h, objectById(h, 42), rng).text, "water the plant");
    const std::string sink = describeRemoteObject(h, objectById(h, 30), rng).text;
    clean |= hasPhrase(sink, "clean the sink") || hasPhrase(sink, "wash the sink");
  }
  EXPECT_TRUE(water);
  EXPECT_TRUE(clean);
  // One floor: no floor phrase.
  House flat = emptyRoom();
  flat.objects = {makeObject(1, "sofa", "sofa", 0, 0, {0, 0, 2, 1}, 0.8)};
  for (uint64_t seed = 0; seed < 20; ++seed) {
    Rng rng(seed);
    const std::string t = describeRemoteObject(flat, flat.objects[0], rng).text;
    EXPECT_TRUE(hasPhrase(t, "living room")) << t;
    EXPECT_FALSE(hasPhrase(t, "level") || hasPhrase(t, "floor") || hasPhrase(t, "upstairs")) << t;
  }
}

TEST(Instructions, BadInputThrows) {
  const House h = testHouse();
  Rng rng(1);
  EXPECT_THROW(describePath(h, {}, 0.0, 3, rng), Error);
  EXPECT_THROW(describePath(h, {at(1, 1, 0)}, 0.0, 3, rng), Error);
  EXPECT_THROW(describePath(h, {at(1, 1, 0), at(2, 2, 8)}, 0.0, 3, rng), Error);
  EXPECT_THROW(describePath(h, {at(1, 1, -1), at(2, 2, 0)}, 0.0, 3, rng), Error);
  EXPECT_THROW(describePath(h, {at(1, 1, 0), at(2, 2, 0)}, 0.0, -1, rng), Error);
  EXPECT_THROW(describePath(h, {at(1, 1, 0), {std::nan(""), 2, kEye, 0}}, 0.0, 3, rng), Error);
  EXPECT_TRUE(describePath(h, {at(1, 1, 0), at(2, 2, 0)}, 0.0, 0, rng).empty());
  Object bad = h.objects[0];
  bad.room = 100;
  EXPECT_THROW(describeRemoteObject(h, bad, rng), Error);
  try {
    describePath(h, {at(1, 1, 0), at(2, 2, 8)}, 0.0, 3, rng);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("step 1"), std::string::npos) << e.what();
  }
}

// Door-to-door walks through generated houses (stairs included): the same honesty and length
// checks on houses with many rooms of one type and furniture everywhere.
std::vector<PathStep> walkThrough(const House& h, int32_t from, int32_t to) {
  // BFS over doors and stairs.
  std::map<int32_t, int32_t> parent{{from, from}};
  std::deque<int32_t> queue{from};
  auto neighbours = [&](int32_t r) {
    std::vector<int32_t> out;
    for (const Door& d : h.doors) {
      if (d.roomA == r && d.roomB >= 0) out.push_back(d.roomB);
      if (d.roomB == r && d.roomA >= 0) out.push_back(d.roomA);
    }
    for (const Stairs& s : h.stairs) {
      if (s.lowerRoom == r) out.push_back(s.upperRoom);
      if (s.upperRoom == r) out.push_back(s.lowerRoom);
    }
    return out;
  };
  while (!queue.empty()) {
    const int32_t r = queue.front();
    queue.pop_front();
    for (int32_t n : neighbours(r))
      if (parent.emplace(n, r).second) queue.push_back(n);
  }
  std::vector<PathStep> path;
  if (!parent.count(to)) return path;
  std::vector<int32_t> rooms{to};
  while (rooms.back() != from) rooms.push_back(parent[rooms.back()]);
  std::reverse(rooms.begin(), rooms.end());
  auto centre = [&](int32_t r) {
    const Room& room = h.rooms[static_cast<size_t>(r)];
    return PathStep{room.rect.centerX(), room.rect.centerY(), h.floorZ(room.floor) + kEye, r};
  };
  path.push_back(centre(rooms[0]));
  for (size_t k = 1; k < rooms.size(); ++k) {
    const int32_t a = rooms[k - 1], b = rooms[k];
    const Room& ra = h.rooms[static_cast<size_t>(a)];
    const Room& rb = h.rooms[static_cast<size_t>(b)];
    if (ra.floor != rb.floor) {  // the flight: bottom, then top
      for (const Stairs& s : h.stairs) {
        if (!((s.lowerRoom == a && s.upperRoom == b) || (s.lowerRoom == b && s.upperRoom == a)))
          continue;
        const bool up = rb.floor > ra.floor;
        const double bx = s.ascendsAlongX ? s.rect.x0 + 0.2 : s.rect.centerX();
        const double by = s.ascendsAlongX ? s.rect.centerY() : s.rect.y0 + 0.2;
        const double tx = s.ascendsAlongX ? s.rect.x1 - 0.2 : s.rect.centerX();
        const double ty = s.ascendsAlongX ? s.rect.centerY() : s.rect.y1 - 0.2;
        const double za = h.floorZ(ra.floor) + kEye, zb = h.floorZ(rb.floor) + kEye;
        path.push_back({up ? bx : tx, up ? by : ty, za, a});
        path.push_back({up ? tx : bx, up ? ty : by, zb, b});
      }
    } else {
      for (const Door& d : h.doors) {
        if (!((d.roomA == a && d.roomB == b) || (d.roomA == b && d.roomB == a))) continue;
        const double ox = d.vertical() ? 0.4 : 0, oy = d.vertical() ? 0 : 0.4;
        PathStep p{d.centerX() - ox, d.centerY() - oy, h.floorZ(ra.floor) + kEye, a};
        PathStep q{d.centerX() + ox, d.centerY() + oy, p.z, b};
        if (!ra.rect.contains(p.x, p.y)) std::swap(p.x, q.x), std::swap(p.y, q.y);
        path.push_back(p);
        path.push_back(q);
        break;
      }
    }
    path.push_back(centre(b));
  }
  return path;
}

TEST(Instructions, GeneratedHousesStayHonest) {
  int checked = 0, stairs = 0;
  for (int32_t index = 0; index < 16; ++index) {
    House h;
    try {
      h = generateHouse(7, index);
    } catch (const Error& e) {
      GTEST_SKIP() << "house generator failed: " << e.what();
    }
    Rng pick(100 + static_cast<uint64_t>(index));
    const int64_t numRooms = static_cast<int64_t>(h.rooms.size());
    for (int trial = 0; trial < 15; ++trial) {
      const auto from = static_cast<int32_t>(pick.uniformInt(0, numRooms - 1));
      const auto to = static_cast<int32_t>(pick.uniformInt(0, numRooms - 1));
      const std::vector<PathStep> path = walkThrough(h, from, to);
      if (path.size() < 2) continue;
      const bool climbs = std::abs(path.front().z - path.back().z) > 1.5;
      Rng rng(static_cast<uint64_t>(trial));
      const auto ins = describePath(h, path, pick.uniform() * 6.28, 3, rng);
      for (const Instruction& i : ins) {
        expectHonest(h, path, i);
        EXPECT_GE(wordCount(i.text), 15) << i.text;
        EXPECT_LE(wordCount(i.text), 60) << i.text;
        if (climbs) {
          std::ostringstream steps;
          for (const PathStep& p : path)
            steps << "(" << p.x << "," << p.y << "," << p.z << " r" << p.room << ") ";
          EXPECT_TRUE(hasPhrase(i.text, "stairs")) << i.text << "\n" << steps.str();
        }
        ++checked;
      }
      stairs += climbs;
      EXPECT_NE(ins[0].text, ins[1].text);
      EXPECT_NE(ins[1].text, ins[2].text);
      EXPECT_NE(ins[0].text, ins[2].text);
    }
    for (const Object& o : h.objects) {
      Rng rng(static_cast<uint64_t>(o.objId));
      const Instruction r = describeRemoteObject(h, o, rng);
      EXPECT_TRUE(hasPhrase(r.text, objectNoun(h, o))) << r.text;
      EXPECT_TRUE(hasPhrase(r.text, roomTypeName(h.rooms[static_cast<size_t>(o.room)].type)))
          << r.text;
    }
  }
  EXPECT_GT(checked, 100);
  std::cout << checked << " generated-house instructions checked, " << stairs
            << " walks change floor\n";
}

TEST(Instructions, PrintSamplesForAHuman) {
  const House h = testHouse();
  Rng rng(2024);
  std::cout << "--- R2R-style ---\n";
  for (const auto& ins : describePath(h, upstairs(), 0.0, 3, rng)) std::cout << ins.text << "\n";
  for (const auto& ins : describePath(h, toKitchen(), 0.0, 2, rng)) std::cout << ins.text << "\n";
  std::cout << "--- REVERIE-style ---\n";
  for (int64_t id : {12, 30, 42})
    std::cout << describeRemoteObject(h, objectById(h, id), rng).text << "\n";
}

}  // namespace
}  // namespace winnav::world
