#include "winnav/world/Renderer.h"
#include "winnav/world/ImageFile.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/core/Parallel.h"
#include "winnav/core/ViewGrid.h"

namespace winnav::world {

// ---------------------------------------------------------------------------------------------
// Precomputed scene. Everything the inner loop touches is flat and index-linked so that a ray
// costs a few slab tests per room it crosses, with no allocation and no indirection beyond
// vector indexing.

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int32_t kMaxSteps = 64;  // room transitions per ray before giving up (black)

// Wall sides of a room: 0 = x0 (west), 1 = x1 (east), 2 = y0 (south), 3 = y1 (north).
enum Side : int32_t { kWest = 0, kEast = 1, kSouth = 2, kNorth = 3 };

struct Opening {
  double a0, a1;   // interval along the wall (y for west/east walls, x for south/north)
  double zTop;     // absolute top of the opening; the bottom is the room floor
  int32_t toRoom;  // neighbour, −1 = outside
};

enum class BoxKind : uint8_t { kObject, kStep };

struct Box {
  double lo[3], hi[3];
  float colour[3];
  Material material;
  BoxKind kind;
  uint32_t seed;
};

struct RoomGeom {
  double x0, y0, x1, y1, zFloor, zCeil;
  int32_t floor;
  int32_t openBegin[4], openEnd[4];
  int32_t boxBegin, boxEnd;
  // Stairwell: the floor is open over floorHole (to `below`), the ceiling over ceilHole (to
  // `above`).
  int32_t below = -1, above = -1;
  double fh[4] = {0, 0, 0, 0}, ch[4] = {0, 0, 0, 0};  // hole rects x0, y0, x1, y1
  float wallColour[3], floorColour[3];
  Material wallMaterial, floorMaterial;
  uint32_t seed;
};

inline bool inRect(const double r[4], double x, double y) {
  return x >= r[0] && x <= r[2] && y >= r[1] && y <= r[3];
}

// ---------------------------------------------------------------------------------------------
// Procedural textures: integer hashing of lattice cells, value noise, per-material patterns.
// Coordinates are metres on the surface; scales are chosen so that at 160×120 and room
// distances the patterns give pixel-scale corners (plank ends, grout crossings, plaid) that
// FAST/ORB can latch on to.

inline uint32_t hash3(int32_t x, int32_t y, uint32_t s) {
  uint32_t h = s * 0x9E3779B1u ^ static_cast<uint32_t>(x) * 0x85EBCA77u ^
               static_cast<uint32_t>(y) * 0xC2B2AE3Du;
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

inline float rnd(int32_t x, int32_t y, uint32_t s) {
  return static_cast<float>(hash3(x, y, s) >> 8) * (1.0f / 16777216.0f);
}

inline int32_t ifloor(float v) {
  const int32_t i = static_cast<int32_t>(v);
  return i - (v < static_cast<float>(i) ? 1 : 0);
}

inline float cell(float u, float v, uint32_t s) { return rnd(ifloor(u), ifloor(v), s); }

inline float noise(float x, float y, uint32_t s) {
  const int32_t ix = ifloor(x), iy = ifloor(y);
  float fx = x - static_cast<float>(ix), fy = y - static_cast<float>(iy);
  fx = fx * fx * (3.0f - 2.0f * fx);
  fy = fy * fy * (3.0f - 2.0f * fy);
  const float a = rnd(ix, iy, s), b = rnd(ix + 1, iy, s);
  const float c = rnd(ix, iy + 1, s), d = rnd(ix + 1, iy + 1, s);
  const float top = a + (b - a) * fx, bottom = c + (d - c) * fx;
  return top + (bottom - top) * fy;
}

inline float fract(float v) { return v - static_cast<float>(ifloor(v)); }

inline void setRgb(float out[3], float r, float g, float b) {
  out[0] = r;
  out[1] = g;
  out[2] = b;
}

inline void scaled(float out[3], const float c[3], float m) {
  setRgb(out, c[0] * m, c[1] * m, c[2] * m);
}

// Colour of material `mat` with base colour `c` at surface point (u, v) metres.
void pattern(Material mat, const float c[3], float u, float v, uint32_t seed, float out[3]) {
  switch (mat) {
    case Material::kPaint: {
      // Stucco: soft blotches plus fine speckle.
      const float m = 0.86f + 0.14f * noise(u * 6.0f, v * 6.0f, seed) +
                      0.26f * (noise(u * 30.0f, v * 30.0f, seed + 1) - 0.5f);
      scaled(out, c, m);
      return;
    }
    case Material::kTile: {
      const float s = 1.0f / 0.40f;
      const float tu = u * s, tv = v * s;
      const float fu = fract(tu), fv = fract(tv);
      if (fu < 0.05f || fv < 0.05f) {
        setRgb(out, 0.45f * c[0] + 40, 0.45f * c[1] + 40, 0.45f * c[2] + 40);  // grout
        return;
      }
      const float m = 0.78f + 0.30f * cell(tu, tv, seed) + 0.10f * noise(u * 9, v * 9, seed + 2);
      scaled(out, c, m);
      return;
    }
    case Material::kWood: {
      // Planks 0.15 m wide along u, 1.1 m long, staggered; grain stretched along u.
      const float tv = v * (1.0f / 0.15f);
      const int32_t row = ifloor(tv);
      const float fv = tv - static_cast<float>(row);
      const float tu = (u + 3.0f * rnd(row, 7, seed)) * (1.0f / 1.1f);
      const int32_t col = ifloor(tu);
      const float fu = tu - static_cast<float>(col);
      if (fv < 0.07f || fu < 0.012f) {
        scaled(out, c, 0.45f);
        return;
      }
      const float tone = 0.72f + 0.36f * rnd(col, row, seed + 3);
      const float grain =
          0.82f + 0.22f * noise(u * 2.5f + 13.0f * static_cast<float>(row), v * 40.0f, seed + 4);
      scaled(out, c, tone * grain);
      return;
    }
    case Material::kCarpet: {
      const float m = 0.74f + 0.30f * noise(u * 5.0f, v * 5.0f, seed) +
                      0.22f * (cell(u * 55.0f, v * 55.0f, seed + 5) - 0.5f);
      scaled(out, c, m);
      return;
    }
    case Material::kStone: {
      // Staggered blocks 0.5 × 0.22 m with mortar.
      const float tv = v * (1.0f / 0.22f);
      const int32_t row = ifloor(tv);
      const float fv = tv - static_cast<float>(row);
      const float tu = (u + 0.25f * static_cast<float>(row & 1)) * 2.0f;
      const int32_t col = ifloor(tu);
      const float fu = tu - static_cast<float>(col);
      if (fv < 0.08f || fu < 0.04f) {
        setRgb(out, 0.4f * c[0] + 30, 0.4f * c[1] + 30, 0.4f * c[2] + 30);
        return;
      }
      const float m = 0.68f + 0.40f * rnd(col, row, seed + 6) +
                      0.14f * (noise(u * 14, v * 14, seed + 7) - 0.5f);
      scaled(out, c, m);
      return;
    }
    case Material::kFabric: {
      // Plaid of 0.2 m checks with a fine weave.
      const int32_t pu = ifloor(u * 5.0f), pv = ifloor(v * 5.0f);
      const float plaid = ((pu + pv) & 1) ? 0.78f : 1.02f;
      const float stripe = (fract(u * 5.0f) < 0.12f || fract(v * 5.0f) < 0.12f) ? 0.8f : 1.0f;
      const float weave = ((ifloor(u * 80.0f) + ifloor(v * 80.0f)) & 1) ? 0.94f : 1.04f;
      scaled(out, c, plaid * stripe * weave);
      return;
    }
    case Material::kMetal: {
      const float brushed = 0.84f + 0.16f * rnd(0, ifloor(v * 120.0f), seed + 8);
      const float sheen = 0.85f + 0.3f * noise(u * 1.5f, v * 3.0f, seed + 9);
      scaled(out, c, brushed * sheen);
      return;
    }
    case Material::kCeramic: {
      const float tu = u * (1.0f / 0.12f), tv = v * (1.0f / 0.12f);
      if (fract(tu) < 0.07f || fract(tv) < 0.07f) {
        setRgb(out, 0.6f * c[0] + 70, 0.6f * c[1] + 70, 0.6f * c[2] + 70);
        return;
      }
      scaled(out, c, 0.82f + 0.22f * cell(tu, tv, seed + 10));
      return;
    }
    case Material::kPlant: {
      const float n = noise(u * 14.0f, v * 14.0f, seed + 11);
      const float m = n > 0.55f ? 1.15f : 0.35f + 0.5f * n;
      setRgb(out, c[0] * m * 0.7f, c[1] * m + 20.0f * n, c[2] * m * 0.6f);
      return;
    }
    case Material::kScreen: {
      // A dark screen showing a blocky picture.
      const float r = cell(u * 12.0f, v * 12.0f, seed + 12);
      const float g = cell(u * 12.0f, v * 12.0f, seed + 13);
      setRgb(out, 20 + 120 * r, 25 + 110 * g, 40 + 90 * (1 - r));
      return;
    }
    case Material::kGlass: {
      // Window panes with mullions and a bright sky.
      if (fract(u * 2.0f) < 0.06f || fract(v * 2.0f) < 0.06f) {
        setRgb(out, 235, 235, 230);
        return;
      }
      const float m = 0.85f + 0.15f * fract((u + v) * 1.7f) + 0.1f * noise(u * 4, v * 4, seed);
      setRgb(out, 150 * m + 0.2f * c[0], 190 * m + 0.2f * c[1], 230 * m + 0.1f * c[2]);
      return;
    }
    default:
      scaled(out, c, 1.0f);
      return;
  }
}

// Face brightness by outward normal (a fixed key light from the south-west, above).
constexpr float kShadeWall[4] = {0.92f, 0.74f, 0.84f, 0.66f};  // normal +x, −x, +y, −y
constexpr float kShadeUp = 1.0f;
constexpr float kShadeDown = 0.72f;

inline uint8_t toByte(float v) {
  return static_cast<uint8_t>(v <= 0.0f ? 0.0f : (v >= 255.0f ? 255.0f : v + 0.5f));
}

}  // namespace

struct Renderer::Scene {
  std::vector<RoomGeom> rooms;
  std::vector<Opening> openings;
  std::vector<Box> boxes;
  double floorHeightM = 3.0;
  int32_t numFloors = 1;
};

namespace {

using Scene = Renderer::Scene;

void toFloat(const std::array<uint8_t, 3>& c, float out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = static_cast<float>(c[k]);
}

std::shared_ptr<const Scene> buildScene(const House& house) {
  auto scene = std::make_shared<Scene>();
  scene->floorHeightM = house.floorHeightM;
  scene->numFloors = house.numFloors;
  const size_t numRooms = house.rooms.size();
  std::vector<std::vector<Opening>> perSide(numRooms * 4);
  constexpr double kTol = 1e-6;
  for (const Door& d : house.doors) {
    const int32_t ends[2] = {d.roomA, d.roomB};
    for (int e = 0; e < 2; ++e) {
      const int32_t r = ends[e];
      if (r < 0) continue;
      WINNAV_CHECK(static_cast<size_t>(r) < numRooms, "house '", house.scan, "': door ", d.id,
                   ": room ", r, " does not exist");
      const Rect& rect = house.rooms[static_cast<size_t>(r)].rect;
      int32_t side = -1;
      if (d.vertical()) {
        if (std::abs(d.x0 - rect.x0) < kTol)
          side = kWest;
        else if (std::abs(d.x0 - rect.x1) < kTol)
          side = kEast;
      } else {
        if (std::abs(d.y0 - rect.y0) < kTol)
          side = kSouth;
        else if (std::abs(d.y0 - rect.y1) < kTol)
          side = kNorth;
      }
      WINNAV_CHECK(side >= 0, "house '", house.scan, "': door ", d.id,
                   " does not lie on a wall of room ", r);
      const double a0 = d.vertical() ? std::min(d.y0, d.y1) : std::min(d.x0, d.x1);
      const double a1 = d.vertical() ? std::max(d.y0, d.y1) : std::max(d.x0, d.x1);
      const Room& room = house.rooms[static_cast<size_t>(r)];
      perSide[static_cast<size_t>(r) * 4 + static_cast<size_t>(side)].push_back(
          {a0, a1, house.floorZ(room.floor) + d.heightM, ends[1 - e]});
    }
  }
  std::vector<std::vector<Box>> perRoom(numRooms);
  for (const Object& o : house.objects) {
    if (o.room < 0 || static_cast<size_t>(o.room) >= numRooms) continue;
    const Room& room = house.rooms[static_cast<size_t>(o.room)];
    const double z = house.floorZ(room.floor);
    Box b{{o.footprint.x0, o.footprint.y0, z + o.z0},
          {o.footprint.x1, o.footprint.y1, z + o.z1},
          {0, 0, 0},
          o.material,
          BoxKind::kObject,
          static_cast<uint32_t>(o.objId * 2654435761u)};
    toFloat(o.colour, b.colour);
    perRoom[static_cast<size_t>(o.room)].push_back(b);
  }
  std::vector<RoomGeom> geoms(numRooms);
  for (size_t i = 0; i < numRooms; ++i) {
    const Room& r = house.rooms[i];
    RoomGeom& g = geoms[i];
    g.x0 = r.rect.x0;
    g.y0 = r.rect.y0;
    g.x1 = r.rect.x1;
    g.y1 = r.rect.y1;
    g.floor = r.floor;
    g.zFloor = house.floorZ(r.floor);
    g.zCeil = g.zFloor + house.ceilingHeightM;
    toFloat(r.wallColour, g.wallColour);
    toFloat(r.floorColour, g.floorColour);
    g.wallMaterial = r.wallMaterial;
    g.floorMaterial = r.floorMaterial;
    g.seed = static_cast<uint32_t>(i) * 7919u + 17u;
  }
  // Stairs: a solid flight of steps in both stair rooms, and the stairwell holes.
  for (const Stairs& s : house.stairs) {
    if (s.lowerRoom < 0 || s.upperRoom < 0 || static_cast<size_t>(s.lowerRoom) >= numRooms ||
        static_cast<size_t>(s.upperRoom) >= numRooms)
      continue;
    RoomGeom& lower = geoms[static_cast<size_t>(s.lowerRoom)];
    RoomGeom& upper = geoms[static_cast<size_t>(s.upperRoom)];
    const double hole[4] = {s.rect.x0, s.rect.y0, s.rect.x1, s.rect.y1};
    std::copy(hole, hole + 4, lower.ch);
    std::copy(hole, hole + 4, upper.fh);
    lower.above = s.upperRoom;
    upper.below = s.lowerRoom;
    const double rise = upper.zFloor - lower.zFloor;
    const int32_t numSteps = std::max(2, static_cast<int32_t>(std::lround(rise / 0.18)));
    const double a0 = s.ascendsAlongX ? s.rect.x0 : s.rect.y0;
    const double len = (s.ascendsAlongX ? s.rect.x1 : s.rect.y1) - a0;
    for (int32_t k = 0; k < numSteps; ++k) {
      Box b{{s.rect.x0, s.rect.y0, lower.zFloor},
            {s.rect.x1, s.rect.y1, lower.zFloor + rise * (k + 1) / numSteps},
            {lower.floorColour[0], lower.floorColour[1], lower.floorColour[2]},
            Material::kWood,
            BoxKind::kStep,
            lower.seed + 101u};
      const int axis = s.ascendsAlongX ? 0 : 1;
      b.lo[axis] = a0 + len * k / numSteps;
      b.hi[axis] = a0 + len * (k + 1) / numSteps;
      perRoom[static_cast<size_t>(s.lowerRoom)].push_back(b);
      perRoom[static_cast<size_t>(s.upperRoom)].push_back(b);
    }
    // A balustrade round the stairwell on the upper floor (open at the top of the flight):
    // a hand rail on posts along the two long sides and the low end.
    const float railColour[3] = {96, 66, 44};
    auto addRail = [&](double x0, double y0, double x1, double y1, double z0, double z1) {
      Box b{{x0, y0, upper.zFloor + z0},
            {x1, y1, upper.zFloor + z1},
            {railColour[0], railColour[1], railColour[2]},
            Material::kWood,
            BoxKind::kObject,
            upper.seed + 211u};
      perRoom[static_cast<size_t>(s.upperRoom)].push_back(b);
    };
    constexpr double kRail = 0.05, kRailH = 0.95;
    const Rect& q = s.rect;
    // Segments as (x0, y0, x1, y1) of the rail's footprint.
    std::vector<std::array<double, 4>> sides;
    if (s.ascendsAlongX) {
      sides = {{q.x0, q.y0, q.x1, q.y0 + kRail},
               {q.x0, q.y1 - kRail, q.x1, q.y1},
               {q.x0, q.y0, q.x0 + kRail, q.y1}};
    } else {
      sides = {{q.x0, q.y0, q.x0 + kRail, q.y1},
               {q.x1 - kRail, q.y0, q.x1, q.y1},
               {q.x0, q.y0, q.x1, q.y0 + kRail}};
    }
    for (const auto& r : sides) {
      addRail(r[0], r[1], r[2], r[3], kRailH - 0.06, kRailH);
      const bool alongX = r[2] - r[0] > r[3] - r[1];
      const double railLen = alongX ? r[2] - r[0] : r[3] - r[1];
      const int32_t posts = std::max(2, static_cast<int32_t>(std::ceil(railLen / 0.5)) + 1);
      for (int32_t k = 0; k < posts; ++k) {
        const double a = std::min(railLen - kRail, (railLen - kRail) * k / (posts - 1));
        if (alongX)
          addRail(r[0] + a, r[1], r[0] + a + kRail, r[3], 0, kRailH - 0.06);
        else
          addRail(r[0], r[1] + a, r[2], r[1] + a + kRail, 0, kRailH - 0.06);
      }
    }
  }
  for (size_t i = 0; i < numRooms; ++i) {
    RoomGeom& g = geoms[i];
    for (int side = 0; side < 4; ++side) {
      const auto& list = perSide[i * 4 + static_cast<size_t>(side)];
      g.openBegin[side] = static_cast<int32_t>(scene->openings.size());
      scene->openings.insert(scene->openings.end(), list.begin(), list.end());
      g.openEnd[side] = static_cast<int32_t>(scene->openings.size());
    }
    g.boxBegin = static_cast<int32_t>(scene->boxes.size());
    scene->boxes.insert(scene->boxes.end(), perRoom[i].begin(), perRoom[i].end());
    g.boxEnd = static_cast<int32_t>(scene->boxes.size());
  }
  scene->rooms = std::move(geoms);
  return scene;
}

// ---------------------------------------------------------------------------------------------
// Shading of the surfaces a ray can end on. `t` is the ray parameter = depth (directions are
// f + x·r + y·w with unit forward f, so t is the distance along the optical axis).

inline float distanceFade(double t) { return 1.0f / (1.0f + 0.035f * static_cast<float>(t)); }

inline void store(const float c[3], float shade, uint8_t* rgb) {
  rgb[0] = toByte(c[0] * shade);
  rgb[1] = toByte(c[1] * shade);
  rgb[2] = toByte(c[2] * shade);
}

// Darkening towards the room's walls (cheap ambient occlusion in corners).
inline float wallOcclusion(const RoomGeom& g, double x, double y) {
  const double d = std::min(std::min(x - g.x0, g.x1 - x), std::min(y - g.y0, g.y1 - y));
  return d >= 0.25 ? 1.0f : 0.78f + 0.88f * static_cast<float>(std::max(0.0, d));
}

void shadeWall(const Scene& s, const RoomGeom& g, int32_t side, double a, double z, double t,
               uint8_t* rgb) {
  float c[3];
  const double h = z - g.zFloor;
  // Door frames: a band around each opening on this wall.
  constexpr double kFrame = 0.07;
  bool frame = false;
  for (int32_t k = g.openBegin[side]; k < g.openEnd[side]; ++k) {
    const Opening& o = s.openings[static_cast<size_t>(k)];
    if (a >= o.a0 - kFrame && a <= o.a1 + kFrame && z <= o.zTop + kFrame && h >= 0) {
      frame = true;
      break;
    }
  }
  const uint32_t seed = g.seed + static_cast<uint32_t>(side) * 31u;
  const float u = static_cast<float>(a), v = static_cast<float>(h);
  if (frame) {
    const float wood[3] = {118, 84, 56};
    pattern(Material::kWood, wood, v, u, seed + 3u, c);
  } else if (h < 0.09 && h >= 0) {
    const float base = h > 0.075 ? 0.7f : 0.95f;  // skirting board with a shadow line on top
    setRgb(c, 236 * base, 232 * base, 222 * base);
  } else if (g.zCeil - z < 0.05 && g.zCeil - z >= 0) {
    setRgb(c, 245, 243, 236);  // cornice
  } else {
    pattern(g.wallMaterial, g.wallColour, u, v, seed, c);
  }
  // Walls face into the room: the west wall's normal is +x, and so on.
  const float face = kShadeWall[side];
  const float corner = std::min(
      wallOcclusion(g, side < 2 ? (g.x0 + g.x1) * 0.5 : a, side < 2 ? a : (g.y0 + g.y1) * 0.5),
      1.0f);
  store(c, face * corner * distanceFade(t), rgb);
}

void shadeFloor(const RoomGeom& g, double x, double y, double t, uint8_t* rgb) {
  float c[3];
  pattern(g.floorMaterial, g.floorColour, static_cast<float>(x), static_cast<float>(y), g.seed + 5u,
          c);
  store(c, kShadeUp * wallOcclusion(g, x, y) * distanceFade(t), rgb);
}

void shadeCeiling(const RoomGeom& g, double x, double y, double t, uint8_t* rgb) {
  // A round lamp at the room centre on an off-white stucco ceiling.
  const double cx = 0.5 * (g.x0 + g.x1), cy = 0.5 * (g.y0 + g.y1);
  const double r2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
  float c[3];
  if (r2 < 0.16 * 0.16) {
    setRgb(c, 255, 250, 225);
    store(c, 1.0f, rgb);
    return;
  }
  if (r2 < 0.2 * 0.2) {
    setRgb(c, 150, 145, 135);
  } else {
    const float white[3] = {238, 236, 230};
    pattern(Material::kPaint, white, static_cast<float>(x), static_cast<float>(y), g.seed + 9u, c);
  }
  store(c, kShadeDown * wallOcclusion(g, x, y) * distanceFade(t), rgb);
}

void shadeBox(const Box& b, int axis, bool negativeFace, double x, double y, double z, double t,
              uint8_t* rgb) {
  // In-face coordinates (u, v) and their distance to the face's edges.
  double u, v, u0, u1, v0, v1;
  if (axis == 0) {
    u = y;
    v = z;
    u0 = b.lo[1];
    u1 = b.hi[1];
    v0 = b.lo[2];
    v1 = b.hi[2];
  } else if (axis == 1) {
    u = x;
    v = z;
    u0 = b.lo[0];
    u1 = b.hi[0];
    v0 = b.lo[2];
    v1 = b.hi[2];
  } else {
    u = x;
    v = y;
    u0 = b.lo[0];
    u1 = b.hi[0];
    v0 = b.lo[1];
    v1 = b.hi[1];
  }
  const double edge = std::min(std::min(u - u0, u1 - u), std::min(v - v0, v1 - v));
  float c[3];
  if (b.kind == BoxKind::kStep && axis != 2) {
    const float riser[3] = {232, 228, 218};
    pattern(Material::kPaint, riser, static_cast<float>(u), static_cast<float>(v), b.seed, c);
  } else {
    // Vertical faces keep the texture's long direction horizontal.
    pattern(b.material, b.colour, static_cast<float>(u), static_cast<float>(v), b.seed, c);
  }
  float shade;
  if (axis == 2)
    shade = negativeFace ? kShadeDown : kShadeUp;
  else
    shade = kShadeWall[axis * 2 + (negativeFace ? 1 : 0)];
  if (edge < 0.018) shade *= 0.55f;  // dark seams on box edges
  store(c, shade * distanceFade(t), rgb);
}

void shadeOutside(double ox, double oy, double oz, double dx, double dy, double dz, uint8_t* rgb,
                  float* depth) {
  const double horiz = std::sqrt(dx * dx + dy * dy);
  if (dz < -1e-9) {
    const double t = -oz / dz;
    if (t > 0 && t < 200.0) {
      const float x = static_cast<float>(ox + t * dx), y = static_cast<float>(oy + t * dy);
      const float n = noise(x * 1.5f, y * 1.5f, 4242u);
      const float m = 0.65f + 0.4f * n + 0.25f * (cell(x * 18.0f, y * 18.0f, 4243u) - 0.5f);
      const float grass[3] = {86, 128, 58};
      float c[3];
      scaled(c, grass, m);
      // Haze towards the horizon.
      const float haze = std::min(1.0f, static_cast<float>(t) / 120.0f);
      for (float& v : c) v = v * (1 - haze) + 200.0f * haze;
      store(c, 1.0f, rgb);
      *depth = static_cast<float>(t);
      return;
    }
  }
  const float e = static_cast<float>(std::atan2(dz, horiz));  // elevation of the ray
  const float k = std::min(1.0f, std::max(0.0f, e * 1.6f));
  const float c[3] = {190 - 80 * k, 212 - 62 * k, 238 - 23 * k};
  store(c, 1.0f, rgb);
  *depth = 0;
}

// Traces one ray from (ox, oy, oz) with direction (dx, dy, dz) starting in `room`.
void trace(const Scene& s, int32_t room, double ox, double oy, double oz, double dx, double dy,
           double dz, uint8_t* rgb, float* depth) {
  const double idx = 1.0 / dx, idy = 1.0 / dy, idz = 1.0 / dz;  // ±inf for 0
  const double inv[3] = {idx, idy, idz};
  const bool pos[3] = {idx > 0, idy > 0, idz > 0};
  double tCur = 0;
  const RoomGeom* rooms = s.rooms.data();
  const Box* boxes = s.boxes.data();
  const Opening* openings = s.openings.data();
  enum Event { kWall, kFloor, kFloorFromBelow, kCeil, kCeilFromAbove, kBox };
  for (int32_t step = 0; step < kMaxSteps; ++step) {
    if (room < 0) {
      shadeOutside(ox, oy, oz, dx, dy, dz, rgb, depth);
      return;
    }
    const RoomGeom& g = rooms[room];
    // Exit through a wall: 2-D slab test against the room rectangle.
    const double tx = dx > 0 ? (g.x1 - ox) * idx : (dx < 0 ? (g.x0 - ox) * idx : kInf);
    const double ty = dy > 0 ? (g.y1 - oy) * idy : (dy < 0 ? (g.y0 - oy) * idy : kInf);
    double tEv;
    int32_t side;
    if (tx < ty) {
      tEv = tx;
      side = dx > 0 ? kEast : kWest;
    } else {
      tEv = ty;
      side = dy > 0 ? kNorth : kSouth;
    }
    Event ev = kWall;
    // Floor and ceiling planes (a ray may be between the planes of two floors in a stairwell).
    if (dz > 0) {
      const double tf = (g.zFloor - oz) * idz;
      if (tf > tCur && tf < tEv) {
        tEv = tf;
        ev = kFloorFromBelow;
      }
      const double tc = (g.zCeil - oz) * idz;
      if (tc > tCur && tc < tEv) {
        tEv = tc;
        ev = kCeil;
      }
    } else if (dz < 0) {
      const double tc = (g.zCeil - oz) * idz;
      if (tc > tCur && tc < tEv) {
        tEv = tc;
        ev = kCeilFromAbove;
      }
      const double tf = (g.zFloor - oz) * idz;
      if (tf > tCur && tf < tEv) {
        tEv = tf;
        ev = kFloor;
      }
    }
    // Boxes of this room.
    int32_t hitBox = -1, hitAxis = 0;
    for (int32_t k = g.boxBegin; k < g.boxEnd; ++k) {
      // Slab test; a zero direction component gives ±inf slabs (a miss when outside).
      const Box& b = boxes[k];
      const double n0 = ((pos[0] ? b.lo[0] : b.hi[0]) - ox) * idx;
      const double f0 = ((pos[0] ? b.hi[0] : b.lo[0]) - ox) * idx;
      const double n1 = ((pos[1] ? b.lo[1] : b.hi[1]) - oy) * idy;
      const double f1 = ((pos[1] ? b.hi[1] : b.lo[1]) - oy) * idy;
      const double n2 = ((pos[2] ? b.lo[2] : b.hi[2]) - oz) * idz;
      const double f2 = ((pos[2] ? b.hi[2] : b.lo[2]) - oz) * idz;
      double tNear = n0;
      int32_t axis = 0;
      if (n1 > tNear) {
        tNear = n1;
        axis = 1;
      }
      if (n2 > tNear) {
        tNear = n2;
        axis = 2;
      }
      const double tFar = std::min(f0, std::min(f1, f2));
      if (!(tNear <= tFar) || tNear <= 0 || tNear < tCur || tNear >= tEv) continue;
      tEv = tNear;
      ev = kBox;
      hitBox = k;
      hitAxis = axis;
    }
    const double hx = ox + tEv * dx, hy = oy + tEv * dy, hz = oz + tEv * dz;
    switch (ev) {
      case kBox: {
        *depth = static_cast<float>(tEv);
        shadeBox(boxes[hitBox], hitAxis, inv[hitAxis] > 0, hx, hy, hz, tEv, rgb);
        return;
      }
      case kFloor:
        if (g.below >= 0 && inRect(g.fh, hx, hy)) {
          room = g.below;
          tCur = tEv;
          continue;
        }
        *depth = static_cast<float>(tEv);
        shadeFloor(g, hx, hy, tEv, rgb);
        return;
      case kFloorFromBelow:
      case kCeilFromAbove: {
        const double* hole = ev == kFloorFromBelow ? g.fh : g.ch;
        const bool open = ev == kFloorFromBelow ? g.below >= 0 : g.above >= 0;
        if (open && inRect(hole, hx, hy)) {
          tCur = tEv;
          continue;
        }
        // The slab between two floors seen from inside the stairwell.
        const float slab[3] = {120, 116, 110};
        *depth = static_cast<float>(tEv);
        store(slab, distanceFade(tEv), rgb);
        return;
      }
      case kCeil:
        if (g.above >= 0 && inRect(g.ch, hx, hy)) {
          room = g.above;
          tCur = tEv;
          continue;
        }
        *depth = static_cast<float>(tEv);
        shadeCeiling(g, hx, hy, tEv, rgb);
        return;
      case kWall: {
        const double a = side < 2 ? hy : hx;
        int32_t next = -2;
        if (hz >= g.zFloor) {
          for (int32_t k = g.openBegin[side]; k < g.openEnd[side]; ++k) {
            const Opening& o = openings[k];
            if (a >= o.a0 && a <= o.a1 && hz <= o.zTop) {
              next = o.toRoom;
              break;
            }
          }
        }
        if (next != -2) {
          room = next;
          tCur = tEv;
          continue;
        }
        *depth = static_cast<float>(tEv);
        shadeWall(s, g, side, a, hz, tEv, rgb);
        return;
      }
    }
  }
  rgb[0] = rgb[1] = rgb[2] = 0;
  *depth = 0;
}

int32_t startRoom(const Scene& s, double x, double y, double z) {
  const int32_t floor = std::clamp(static_cast<int32_t>(std::floor(z / s.floorHeightM)), 0,
                                   std::max(0, s.numFloors - 1));
  int32_t room = -1;
  for (size_t i = 0; i < s.rooms.size(); ++i) {
    const RoomGeom& g = s.rooms[i];
    if (g.floor == floor && x >= g.x0 && x <= g.x1 && y >= g.y0 && y <= g.y1) {
      room = static_cast<int32_t>(i);
      break;
    }
  }
  if (room >= 0) {
    const RoomGeom& g = s.rooms[static_cast<size_t>(room)];
    if (z > g.zCeil && g.above >= 0 && inRect(g.ch, x, y)) room = g.above;
  }
  return room;
}

}  // namespace

void RenderConfig::validate() const { validateFields(*this, "RenderConfig"); }

Renderer::Renderer(const House& house, const RenderConfig& config) : config_(config) {
  config_.validate();
  WINNAV_CHECK(house.floorHeightM > 0, "house '", house.scan, "': floorHeightM must be > 0, got ",
               house.floorHeightM);
  scene_ = buildScene(house);
}

void Renderer::renderView(double x, double y, double z, int32_t viewIndex, ViewImage& out) const {
  WINNAV_CHECK(viewIndex >= 0 && viewIndex < kNumViews, "renderView: view index must be 0..35, got ",
               viewIndex);
  WINNAV_CHECK(std::isfinite(x) && std::isfinite(y) && std::isfinite(z),
               "renderView: camera position must be finite, got (", x, ", ", y, ", ", z, ")");
  const int32_t w = config_.widthPx, h = config_.heightPx;
  out.widthPx = w;
  out.heightPx = h;
  out.rgb.resize(static_cast<size_t>(w) * h * 3);
  out.depthM.resize(static_cast<size_t>(w) * h);
  // Camera axes as in Camera.cpp: forward f, right r, up (image −v) w.
  const double heading = viewHeadingRad(viewIndex), elevation = viewElevationRad(viewIndex);
  const double ch = std::cos(heading), sh = std::sin(heading);
  const double ce = std::cos(elevation), se = std::sin(elevation);
  const double f[3] = {sh * ce, ch * ce, se};
  const double r[3] = {ch, -sh, 0};
  const double up[3] = {-sh * se, -ch * se, ce};
  const double focal = 0.5 * h / std::tan(kPi / 6.0);  // VFOV 60°
  const double invFocal = 1.0 / focal;
  const Scene& s = *scene_;
  const int32_t room = startRoom(s, x, y, z);
  uint8_t* rgb = out.rgb.data();
  float* depth = out.depthM.data();
  for (int32_t v = 0; v < h; ++v) {
    const double py = (0.5 * h - (v + 0.5)) * invFocal;
    const double bx = f[0] + py * up[0], by = f[1] + py * up[1], bz = f[2] + py * up[2];
    for (int32_t u = 0; u < w; ++u) {
      const double px = ((u + 0.5) - 0.5 * w) * invFocal;
      const size_t i = static_cast<size_t>(v) * w + u;
      trace(s, room, x, y, z, bx + px * r[0], by + px * r[1], bz, rgb + 3 * i, depth + i);
    }
  }
}

std::vector<ViewImage> Renderer::renderPanorama(double x, double y, double z) const {
  std::vector<ViewImage> views;
  renderPanorama(x, y, z, views);
  return views;
}

void Renderer::renderPanorama(double x, double y, double z, std::vector<ViewImage>& views) const {
  views.resize(kNumViews);
  parallelFor(
      kNumViews,
      [&](int64_t i) {
        renderView(x, y, z, static_cast<int32_t>(i), views[static_cast<size_t>(i)]);
      },
      config_.threads);
}

// ---------------------------------------------------------------------------------------------
// PNG output.

namespace {

void checkView(const ViewImage& view, const std::filesystem::path& file) {
  WINNAV_CHECK(view.widthPx > 0 && view.heightPx > 0 &&
                   view.rgb.size() == static_cast<size_t>(view.widthPx) * view.heightPx * 3 &&
                   view.depthM.size() == static_cast<size_t>(view.widthPx) * view.heightPx,
               file.string(), ": view image has inconsistent size ", view.widthPx, "x",
               view.heightPx);
}

cv::Mat bgrOf(const ViewImage& view) {
  cv::Mat rgb(view.heightPx, view.widthPx, CV_8UC3, const_cast<uint8_t*>(view.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace

void writeViewPng(const ViewImage& view, const std::filesystem::path& pngFile) {
  checkView(view, pngFile);
  writeImageFile(bgrOf(view), pngFile);
}

void writeDepthPng(const ViewImage& view, const std::filesystem::path& pngFile) {
  checkView(view, pngFile);
  cv::Mat mm(view.heightPx, view.widthPx, CV_16UC1);
  for (int32_t v = 0; v < view.heightPx; ++v) {
    auto* row = mm.ptr<uint16_t>(v);
    for (int32_t u = 0; u < view.widthPx; ++u) {
      const double d = view.depthM[static_cast<size_t>(v) * view.widthPx + u] * 1000.0;
      row[u] = static_cast<uint16_t>(std::clamp(std::lround(d), 0L, 65535L));
    }
  }
  writeImageFile(mm, pngFile);
}

void writePanoramaStrip(const std::vector<ViewImage>& views36, const std::filesystem::path& pngFile,
                        bool horizonOnly) {
  WINNAV_CHECK(views36.size() == static_cast<size_t>(kNumViews), pngFile.string(), ": panorama needs 36 views, got ",
               views36.size());
  const int32_t w = views36[0].widthPx, h = views36[0].heightPx;
  for (const ViewImage& v : views36) {
    checkView(v, pngFile);
    WINNAV_CHECK(v.widthPx == w && v.heightPx == h, pngFile.string(),
                 ": panorama views differ in size");
  }
  const int32_t rows = horizonOnly ? 1 : 3;
  cv::Mat strip(rows * h, kHeadingCount * w, CV_8UC3);
  for (int32_t row = 0; row < rows; ++row) {
    const int32_t level = horizonOnly ? 1 : 2 - row;  // top row looks up
    for (int32_t k = 0; k < kHeadingCount; ++k) {
      bgrOf(views36[static_cast<size_t>(level * kHeadingCount + k)])
          .copyTo(strip(cv::Rect(k * w, row * h, w, h)));
    }
  }
  writeImageFile(strip, pngFile);
}

}  // namespace winnav::world
