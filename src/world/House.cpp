#include "winnav/world/House.h"

#include <cmath>
#include <fstream>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/io/JsonReader.h"

namespace winnav::world {

int32_t House::roomAt(double x, double y, int32_t floor) const {
  for (const Room& r : rooms) {
    if (r.floor == floor && r.rect.contains(x, y)) return r.id;
  }
  return -1;
}

namespace {

using io::Json;

Json rectJson(const Rect& r) { return {r.x0, r.y0, r.x1, r.y1}; }
Json rgbJson(const std::array<uint8_t, 3>& c) { return {c[0], c[1], c[2]}; }

Rect readRect(const Json& v, const io::JsonWhere& at) {
  const Json& a = io::asArray(v, at, 4);
  Rect r{io::asFiniteNumber(a[0], at.element(0)), io::asFiniteNumber(a[1], at.element(1)),
         io::asFiniteNumber(a[2], at.element(2)), io::asFiniteNumber(a[3], at.element(3))};
  WINNAV_CHECK(r.x0 < r.x1 && r.y0 < r.y1, at.str(), ": rectangle must have x0 < x1 and y0 < y1");
  return r;
}

std::array<uint8_t, 3> readRgb(const Json& v, const io::JsonWhere& at) {
  const Json& a = io::asArray(v, at, 3);
  std::array<uint8_t, 3> c{};
  for (size_t k = 0; k < 3; ++k) {
    const int64_t x = io::asInt(a[k], at.element(k));
    WINNAV_CHECK(x >= 0 && x <= 255, at.element(k).str(), ": colour must be 0..255, got ", x);
    c[k] = static_cast<uint8_t>(x);
  }
  return c;
}

// An integer in [lo, hi], checked before narrowing (4294967297 must not become 1).
int32_t readInt(const Json& v, const io::JsonWhere& at, int64_t lo, int64_t hi) {
  const int64_t x = io::asInt(v, at);
  WINNAV_CHECK(x >= lo && x <= hi, at.str(), ": must be ", lo, "..", hi, ", got ", x);
  return static_cast<int32_t>(x);
}

bool onEdge(const Door& d, const Rect& r) {
  constexpr double kTol = 1e-6;
  if (d.vertical()) {
    return (std::abs(d.x0 - r.x0) < kTol || std::abs(d.x0 - r.x1) < kTol) && d.y0 >= r.y0 - kTol && d.y1 <= r.y1 + kTol;
  }
  return (std::abs(d.y0 - r.y0) < kTol || std::abs(d.y0 - r.y1) < kTol) && d.x0 >= r.x0 - kTol && d.x1 <= r.x1 + kTol;
}

Material readMaterial(const Json& v, const io::JsonWhere& at) {
  const int64_t m = io::asInt(v, at);
  WINNAV_CHECK(m >= 0 && m < static_cast<int64_t>(Material::kCount), at.str(),
               ": unknown material ", m);
  return static_cast<Material>(m);
}

}  // namespace

void writeHouse(const House& house, const std::filesystem::path& file) {
  Json rooms = Json::array(), doors = Json::array(), objects = Json::array(),
       stairs = Json::array();
  for (const Room& r : house.rooms) {
    rooms.push_back({{"id", r.id}, {"type", r.type}, {"name", roomTypeName(r.type)},
                     {"floor", r.floor}, {"rect", rectJson(r.rect)},
                     {"floorMaterial", static_cast<int>(r.floorMaterial)},
                     {"wallMaterial", static_cast<int>(r.wallMaterial)},
                     {"wallColour", rgbJson(r.wallColour)}, {"floorColour", rgbJson(r.floorColour)}});
  }
  for (const Door& d : house.doors) {
    doors.push_back({{"id", d.id}, {"rooms", {d.roomA, d.roomB}}, {"floor", d.floor},
                     {"segment", {d.x0, d.y0, d.x1, d.y1}}, {"height", d.heightM}});
  }
  for (const Object& o : house.objects) {
    objects.push_back({{"objId", o.objId}, {"category", o.category}, {"name", o.name},
                       {"room", o.room}, {"floor", o.floor}, {"footprint", rectJson(o.footprint)},
                       {"z", {o.z0, o.z1}}, {"material", static_cast<int>(o.material)},
                       {"colour", rgbJson(o.colour)}, {"blocksWalking", o.blocksWalking}});
  }
  for (const Stairs& s : house.stairs) {
    stairs.push_back({{"rooms", {s.lowerRoom, s.upperRoom}}, {"rect", rectJson(s.rect)},
                      {"ascendsAlongX", s.ascendsAlongX}});
  }
  const Json doc = {{"scan", house.scan},           {"numFloors", house.numFloors},
                    {"floorHeight", house.floorHeightM}, {"ceilingHeight", house.ceilingHeightM},
                    {"cameraHeight", house.cameraHeightM}, {"rooms", rooms},
                    {"doors", doors},                {"objects", objects},
                    {"stairs", stairs}};
  writeFileAtomically(file, doc.dump(1) + '\n');
}

House readHouse(const std::filesystem::path& file) {
  const Json doc = io::readJsonFile(file);
  const io::JsonWhere where(file.string());
  House h;
  h.scan = io::asString(io::requireField(doc, "scan", where), where.field("scan"));
  h.numFloors = readInt(io::requireField(doc, "numFloors", where), where.field("numFloors"), 1, 8);
  h.floorHeightM = io::asFiniteNumber(io::requireField(doc, "floorHeight", where), where.field("floorHeight"));
  h.ceilingHeightM = io::asFiniteNumber(io::requireField(doc, "ceilingHeight", where), where.field("ceilingHeight"));
  h.cameraHeightM = io::asFiniteNumber(io::requireField(doc, "cameraHeight", where), where.field("cameraHeight"));
  WINNAV_CHECK(h.ceilingHeightM > h.cameraHeightM && h.floorHeightM >= h.ceilingHeightM,
               where.str(), ": need cameraHeight < ceilingHeight <= floorHeight");
  const io::JsonWhere roomsAt = where.field("rooms");
  const Json& rooms = io::asArray(io::requireField(doc, "rooms", where), roomsAt);
  for (size_t i = 0; i < rooms.size(); ++i) {
    const io::JsonWhere at = roomsAt.element(i);
    Room r;
    r.id = readInt(io::requireField(rooms[i], "id", at), at.field("id"), 0, 100000);
    WINNAV_CHECK(r.id == static_cast<int32_t>(i), at.field("id").str(), ": must equal its index ", i);
    r.type = io::asString(io::requireField(rooms[i], "type", at), at.field("type"));
    r.floor = readInt(io::requireField(rooms[i], "floor", at), at.field("floor"), 0, h.numFloors - 1);
    WINNAV_CHECK(roomTypeName(r.type) != r.type, at.field("type").str(), ": unknown room code '", r.type,
                 "' (expected a Matterport3D region code such as b, k, h)");
    r.rect = readRect(io::requireField(rooms[i], "rect", at), at.field("rect"));
    WINNAV_CHECK(std::abs(r.rect.x0) <= 1000 && std::abs(r.rect.x1) <= 1000 && std::abs(r.rect.y0) <= 1000 &&
                     std::abs(r.rect.y1) <= 1000,
                 at.field("rect").str(), ": coordinates must lie within ±1000 m");
    r.floorMaterial = readMaterial(io::requireField(rooms[i], "floorMaterial", at), at.field("floorMaterial"));
    r.wallMaterial = readMaterial(io::requireField(rooms[i], "wallMaterial", at), at.field("wallMaterial"));
    r.wallColour = readRgb(io::requireField(rooms[i], "wallColour", at), at.field("wallColour"));
    r.floorColour = readRgb(io::requireField(rooms[i], "floorColour", at), at.field("floorColour"));
    h.rooms.push_back(r);
  }
  auto roomRef = [&](const Json& v, const io::JsonWhere& at, bool allowOutside) {
    const int64_t id = io::asInt(v, at);
    WINNAV_CHECK((allowOutside && id == -1) || (id >= 0 && id < static_cast<int64_t>(h.rooms.size())),
                 at.str(), ": no room ", id);
    return static_cast<int32_t>(id);
  };
  const io::JsonWhere doorsAt = where.field("doors");
  const Json& doors = io::asArray(io::requireField(doc, "doors", where), doorsAt);
  for (size_t i = 0; i < doors.size(); ++i) {
    const io::JsonWhere at = doorsAt.element(i);
    Door d;
    d.id = static_cast<int32_t>(i);
    const Json& rr = io::asArray(io::requireField(doors[i], "rooms", at), at.field("rooms"), 2);
    d.roomA = roomRef(rr[0], at.field("rooms").element(0), false);
    d.roomB = roomRef(rr[1], at.field("rooms").element(1), true);
    d.floor = readInt(io::requireField(doors[i], "floor", at), at.field("floor"), 0, h.numFloors - 1);
    const Json& seg = io::asArray(io::requireField(doors[i], "segment", at), at.field("segment"), 4);
    d.x0 = io::asFiniteNumber(seg[0], at.field("segment").element(0));
    d.y0 = io::asFiniteNumber(seg[1], at.field("segment").element(1));
    d.x1 = io::asFiniteNumber(seg[2], at.field("segment").element(2));
    d.y1 = io::asFiniteNumber(seg[3], at.field("segment").element(3));
    WINNAV_CHECK((d.x0 == d.x1 && d.y0 < d.y1) || (d.y0 == d.y1 && d.x0 < d.x1), at.field("segment").str(),
                 ": a door must be an axis-aligned segment with increasing coordinates");
    d.heightM = io::asFiniteNumber(io::requireField(doors[i], "height", at), at.field("height"));
    WINNAV_CHECK(d.heightM > 0 && d.heightM <= h.ceilingHeightM, at.field("height").str(),
                 ": must be in (0, ceilingHeight], got ", d.heightM);
    WINNAV_CHECK(d.roomA != d.roomB, at.field("rooms").str(), ": a door joins two different rooms");
    for (const int32_t r : {d.roomA, d.roomB}) {
      if (r < 0) continue;
      WINNAV_CHECK(h.rooms[r].floor == d.floor, at.str(), ": room ", r, " is on floor ", h.rooms[r].floor,
                   ", the door on floor ", d.floor);
      WINNAV_CHECK(onEdge(d, h.rooms[r].rect), at.field("segment").str(), ": does not lie on a wall of room ", r);
    }
    h.doors.push_back(d);
  }
  const io::JsonWhere objAt = where.field("objects");
  const Json& objects = io::asArray(io::requireField(doc, "objects", where), objAt);
  for (size_t i = 0; i < objects.size(); ++i) {
    const io::JsonWhere at = objAt.element(i);
    Object o;
    o.objId = io::asInt(io::requireField(objects[i], "objId", at), at.field("objId"));
    for (const Object& other : h.objects) {
      WINNAV_CHECK(other.objId != o.objId, at.field("objId").str(), ": objId ", o.objId, " is used twice");
    }
    o.category = io::asString(io::requireField(objects[i], "category", at), at.field("category"));
    o.name = io::asString(io::requireField(objects[i], "name", at), at.field("name"));
    o.room = roomRef(io::requireField(objects[i], "room", at), at.field("room"), false);
    o.floor = h.rooms[o.room].floor;
    o.footprint = readRect(io::requireField(objects[i], "footprint", at), at.field("footprint"));
    const Json& z = io::asArray(io::requireField(objects[i], "z", at), at.field("z"), 2);
    o.z0 = io::asFiniteNumber(z[0], at.field("z").element(0));
    o.z1 = io::asFiniteNumber(z[1], at.field("z").element(1));
    WINNAV_CHECK(o.z0 < o.z1, at.field("z").str(), ": bottom must be below top");
    o.material = readMaterial(io::requireField(objects[i], "material", at), at.field("material"));
    o.colour = readRgb(io::requireField(objects[i], "colour", at), at.field("colour"));
    o.blocksWalking = io::asBool(io::requireField(objects[i], "blocksWalking", at), at.field("blocksWalking"));
    h.objects.push_back(o);
  }
  const io::JsonWhere stairsAt = where.field("stairs");
  const Json& stairs = io::asArray(io::requireField(doc, "stairs", where), stairsAt);
  for (size_t i = 0; i < stairs.size(); ++i) {
    const io::JsonWhere at = stairsAt.element(i);
    Stairs s;
    const Json& rr = io::asArray(io::requireField(stairs[i], "rooms", at), at.field("rooms"), 2);
    s.lowerRoom = roomRef(rr[0], at.field("rooms").element(0), false);
    s.upperRoom = roomRef(rr[1], at.field("rooms").element(1), false);
    s.rect = readRect(io::requireField(stairs[i], "rect", at), at.field("rect"));
    s.ascendsAlongX = io::asBool(io::requireField(stairs[i], "ascendsAlongX", at), at.field("ascendsAlongX"));
    WINNAV_CHECK(h.rooms[s.upperRoom].floor == h.rooms[s.lowerRoom].floor + 1, at.field("rooms").str(),
                 ": the upper room must be one floor above the lower room");
    h.stairs.push_back(s);
  }
  return h;
}

}  // namespace winnav::world
