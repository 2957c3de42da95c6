// The semantic sensor: layout, oracle values recomputed from the raw files, noise rates,
// determinism, no use of labels of unseen viewpoints, and exact procedural geometry.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "winnav/core/Error.h"
#include "winnav/core/Paths.h"
#include "winnav/features/SemanticSensor.h"
#include "winnav/io/Connectivity.h"
#include "winnav/world/House.h"
#include "winnav/world/WorldDataset.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace winnav;
using namespace winnav::features;

namespace {

constexpr double kPiD = 3.14159265358979323846;

std::optional<fs::path> mp3dRoot() {
  const auto shared = sharedDataDir();
  if (!shared || !fs::exists(*shared / "mp3d" / "connectivity" / "scans.txt")) return std::nullopt;
  return *shared / "mp3d";
}

#define REQUIRE_MP3D(var)                                                              \
  const auto var##Opt = mp3dRoot();                                                    \
  if (!var##Opt)                                                                       \
    GTEST_SKIP() << "shared data not found at ../shared/data; set WINNAV_SHARED_DATA"; \
  const fs::path var = *var##Opt

// A fresh folder removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    static std::atomic<int> counter{0};
    path = fs::temp_directory_path() /
           ("winnav_semantic_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) +
            "_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

json readJson(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

void writeJson(const json& value, const fs::path& file) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << value.dump();
}

// A dataset root holding only `scans` of the real data; `editLabels` may change the labels.
void makeSubsetRoot(const fs::path& src, const fs::path& dst, const std::vector<std::string>& scans,
                    const std::function<void(json&)>& editLabels = {}) {
  fs::create_directories(dst / "connectivity");
  fs::create_directories(dst / "REVERIE" / "BBox");
  fs::create_directories(dst / "metadata");
  std::ofstream list(dst / "connectivity" / "scans.txt");
  for (const std::string& scan : scans) {
    list << scan << "\n";
    const std::string name = scan + "_connectivity.json";
    fs::copy_file(src / "connectivity" / name, dst / "connectivity" / name);
  }
  list.close();
  for (const auto& entry : fs::directory_iterator(src / "REVERIE" / "BBox")) {
    const std::string name = entry.path().filename().string();
    for (const std::string& scan : scans) {
      if (name.rfind(scan + "_", 0) == 0)
        fs::copy_file(entry.path(), dst / "REVERIE" / "BBox" / name);
    }
  }
  fs::copy_file(src / "metadata" / "category_mapping.tsv",
                dst / "metadata" / "category_mapping.tsv");
  json labels = readJson(src / "regions" / "vp2room_label.json");
  json kept = json::object();
  for (const std::string& scan : scans) kept[scan] = labels["pano_info"][scan];
  labels["pano_info"] = kept;
  if (editLabels) editLabels(labels);
  writeJson(labels, dst / "regions" / "vp2room_label.json");
}

// raw_category → mpcat40index, read independently of the library.
std::map<std::string, int> readMapping(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& s) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream stream(s);
    while (std::getline(stream, cell, '\t')) cells.push_back(cell);
    return cells;
  };
  const auto header = split(line);
  const auto col = [&](const std::string& n) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), n) - header.begin());
  };
  const size_t raw = col("raw_category"), index = col("mpcat40index");
  std::map<std::string, int> mapping;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    if (cells.size() > std::max(raw, index)) mapping[cells[raw]] = std::stoi(cells[index]);
  }
  return mapping;
}

std::vector<float> copyFeatures(const FeatureStore& store, const std::string& key) {
  const float* f = store.features(key);
  return std::vector<float>(f, f + static_cast<size_t>(kNumViews) * store.dim());
}

bool sameStores(const FeatureStore& a, const FeatureStore& b) {
  if (a.keys() != b.keys()) return false;
  for (const std::string& key : a.keys()) {
    if (copyFeatures(a, key) != copyFeatures(b, key)) return false;
    if (!std::equal(a.depthM(key), a.depthM(key) + kNumViews, b.depthM(key))) return false;
  }
  return true;
}

int dominantRoom(const float* row) {
  return static_cast<int>(
      std::max_element(row + kSemanticRoomOffset, row + kSemanticRoomOffset + kNumRoomTypes) -
      (row + kSemanticRoomOffset));
}

}  // namespace

// ---- unit ---------------------------------------------------------------------------------

TEST(SemanticConfig, RejectsBadValues) {
  EXPECT_NO_THROW(SemanticConfig{}.validate());
  for (double noise : {-0.01, 1.01, std::nan("")}) {
    SemanticConfig c;
    c.noise = noise;
    EXPECT_THROW(c.validate(), Error) << noise;
  }
  for (double depth : {0.0, -1.0, std::numeric_limits<double>::infinity(), std::nan("")}) {
    SemanticConfig c;
    c.maxDepthM = depth;
    EXPECT_THROW(c.validate(), Error) << depth;
  }
  SemanticConfig bad;
  bad.noise = 2;
  try {
    buildSemanticFeatures("/nonexistent-winnav-root", bad);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("noise"));
  }
  EXPECT_THROW(buildSemanticFeatures("/nonexistent-winnav-root", SemanticConfig{}), Error);
}

TEST(SemanticLayout, DimensionsAndTables) {
  EXPECT_EQ(semanticDim(), 74);
  EXPECT_EQ(kSemanticObjectOffset, 30);
  EXPECT_EQ(kSemanticDepthOffset, 72);
  EXPECT_EQ(kSemanticDepthOffset + kNumDepthValues, semanticDim());
  EXPECT_EQ(roomTypeIndex("a"), 0);
  EXPECT_EQ(roomTypeIndex("p"), 15);
  EXPECT_EQ(roomTypeIndex("r"), 16);
  EXPECT_EQ(roomTypeIndex("Z"), 29);
  EXPECT_EQ(roomTypeIndex("-"), -1);
  EXPECT_EQ(mpcat40Index("void"), 0);
  EXPECT_EQ(mpcat40Index("chest_of_drawers"), 13);
  EXPECT_EQ(mpcat40Index("unlabeled"), 41);
  EXPECT_EQ(mpcat40Index("sofa bed"), -1);
  EXPECT_EQ(roomConfusionGroup(roomTypeIndex("a")), roomConfusionGroup(roomTypeIndex("t")));
  EXPECT_EQ(roomConfusionGroup(roomTypeIndex("l")), roomConfusionGroup(roomTypeIndex("r")));
  EXPECT_EQ(roomConfusionGroup(roomTypeIndex("k")), roomConfusionGroup(roomTypeIndex("B")));
  EXPECT_NE(roomConfusionGroup(roomTypeIndex("a")), roomConfusionGroup(roomTypeIndex("h")));
  EXPECT_EQ(roomConfusionGroup(roomTypeIndex("b")), -1);
  EXPECT_EQ(roomConfusionGroup(roomTypeIndex("z")), -1);
  EXPECT_EQ(roomConfusionGroup(-1), -1);
}

// ---- real data ----------------------------------------------------------------------------

// Every view of a small real scan, recomputed from the raw JSON by the documented rule.
TEST(SemanticRealData, OracleEqualsHandComputedViews) {
  REQUIRE_MP3D(mp3d);
  const std::string scan = "GdvgFV5R1Z5";
  TempDir dir;
  makeSubsetRoot(mp3d, dir.path, {scan});
  const auto store = buildSemanticFeatures(dir.path, SemanticConfig{});

  const json conn = readJson(mp3d / "connectivity" / (scan + "_connectivity.json"));
  const json labels = readJson(mp3d / "regions" / "vp2room_label.json");
  const json& label2index = labels["label_info"]["label2index"];
  const json& pano = labels["pano_info"][scan];
  const auto mapping = readMapping(mp3d / "metadata" / "category_mapping.tsv");
  const double maxDepth = 10, halfFov = 40.0 * kPiD / 180.0;
  const int dim = semanticDim();
  int included = 0, mixedViews = 0, objectSlots = 0, neighbourDepths = 0;
  for (size_t i = 0; i < conn.size(); ++i) {
    if (!conn[i]["included"].get<bool>()) continue;
    ++included;
    const std::string vp = conn[i]["image_id"];
    const std::string key = featureKey(scan, vp);
    ASSERT_TRUE(store->contains(key));
    const float* got = store->features(key);
    const float* gotDepth = store->depthM(key);
    ASSERT_NE(gotDepth, nullptr);
    const json bbox = readJson(mp3d / "REVERIE" / "BBox" / (scan + "_" + vp + ".json"))[vp];
    auto pos = [&](size_t k) {
      const json& p = conn[k]["pose"];
      return std::array<double, 3>{p[3].get<double>(), p[7].get<double>(), p[11].get<double>()};
    };
    for (int ix = 0; ix < kNumViews; ++ix) {
      std::vector<double> want(static_cast<size_t>(dim), 0.0);
      const double heading = (ix % 12) * kPiD / 6;
      want[label2index[pano[vp]["label"].get<std::string>()].get<size_t>()] += 1.0;
      double nearest = maxDepth;
      for (size_t j = 0; j < conn.size(); ++j) {
        if (j == i || !conn[j]["included"].get<bool>() || !conn[i]["visible"][j].get<bool>())
          continue;
        const auto a = pos(i), b = pos(j);
        const double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
        const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
        double rel = std::atan2(dx, dy) - heading;
        while (rel > kPiD) rel -= 2 * kPiD;
        while (rel < -kPiD) rel += 2 * kPiD;
        if (d > maxDepth || std::abs(rel) > halfFov) continue;
        const std::string neighbour = conn[j]["image_id"];
        want[label2index[pano[neighbour]["label"].get<std::string>()].get<size_t>()] += 1 / (1 + d);
        nearest = std::min(nearest, d);
      }
      double sum = 0;
      for (int k = 0; k < 30; ++k) sum += want[k];
      int types = 0;
      for (int k = 0; k < 30; ++k) {
        want[k] /= sum;
        types += want[k] > 0;
      }
      mixedViews += types >= 2;
      neighbourDepths += nearest < maxDepth;
      for (const auto& [objId, o] : bbox.items()) {
        const auto& views = o["visible_pos"];
        for (size_t k = 0; k < views.size(); ++k) {
          if (views[k].get<int>() != ix) continue;
          std::string raw = o["name"];
          std::replace(raw.begin(), raw.end(), '#', ' ');
          ASSERT_TRUE(mapping.count(raw)) << raw;
          const auto& box = o["bbox2d"][k];
          const double area =
              std::clamp(box[2].get<double>() * box[3].get<double>() / (640.0 * 480.0), 0.0, 1.0);
          double& slot = want[static_cast<size_t>(30 + mapping.at(raw))];
          slot = std::max(slot, area);
        }
      }
      for (int k = 30; k < 72; ++k) objectSlots += want[k] > 0;
      want[72] = nearest / maxDepth;
      want[73] = 1 / (1 + nearest);
      for (int k = 0; k < dim; ++k) {
        ASSERT_NEAR(got[ix * dim + k], want[k], 1e-6) << vp << " view " << ix << " slot " << k;
      }
      ASSERT_NEAR(gotDepth[ix], nearest, 1e-5) << vp << " view " << ix;
    }
  }
  EXPECT_EQ(store->size(), static_cast<size_t>(included));
  // The scan exercises mixtures, objects and neighbour distances, not only the fallbacks.
  EXPECT_GT(mixedViews, 20);
  EXPECT_GT(objectSlots, 50);
  EXPECT_GT(neighbourDepths, 50);
}

TEST(SemanticRealData, NoiseMatchesRequestedRates) {
  REQUIRE_MP3D(mp3d);
  const auto oracle = buildSemanticFeatures(mp3d, SemanticConfig{});
  SemanticConfig noisyConfig;
  noisyConfig.noise = 0.3;
  noisyConfig.seed = 11;
  const auto noisy = buildSemanticFeatures(mp3d, noisyConfig);
  ASSERT_EQ(oracle->size(), 10567u);
  ASSERT_EQ(noisy->keys(), oracle->keys());
  const auto mapping = readMapping(mp3d / "metadata" / "category_mapping.tsv");
  const std::vector<std::string> scans = io::loadScanList(mp3d / "connectivity" / "scans.txt");
  const int dim = semanticDim();
  int64_t confusable = 0, confused = 0, nonConfusableChanged = 0, single = 0, dropped = 0;
  int64_t views = 0, spurious = 0, depthViews = 0;
  double relSq = 0;
  for (size_t s = 0; s < 12; ++s) {  // the first 12 scans are plenty
    const io::ScanConnectivity conn =
        io::loadConnectivity(mp3d / "connectivity" / (scans[s] + "_connectivity.json"));
    for (const io::ViewpointRecord& vp : conn.viewpoints) {
      if (!vp.included) continue;
      const std::string key = featureKey(scans[s], vp.id);
      const float* a = oracle->features(key);
      const float* b = noisy->features(key);
      const float* da = oracle->depthM(key);
      const float* db = noisy->depthM(key);
      // Sightings per (view, category), to know where one drop empties a slot.
      std::vector<std::array<int, 42>> sightings(36);
      for (auto& row : sightings) row.fill(0);
      const json bbox =
          readJson(mp3d / "REVERIE" / "BBox" / (scans[s] + "_" + vp.id + ".json"))[vp.id];
      for (const auto& [objId, o] : bbox.items()) {
        std::string raw = o["name"];
        std::replace(raw.begin(), raw.end(), '#', ' ');
        for (const auto& v : o["visible_pos"]) ++sightings[v.get<size_t>()][mapping.at(raw)];
      }
      for (int ix = 0; ix < kNumViews; ++ix) {
        const float* ra = a + ix * dim;
        const float* rb = b + ix * dim;
        bool roomChanged = false;
        for (int k = 0; k < kNumRoomTypes; ++k) roomChanged |= std::abs(ra[k] - rb[k]) > 1e-6f;
        if (ix / 12 == 1) {
          if (roomConfusionGroup(dominantRoom(ra)) >= 0) {
            ++confusable;
            confused += roomChanged;
          } else {
            nonConfusableChanged += roomChanged;
          }
        }
        ++views;
        bool extra = false;
        for (int c = 0; c < 42; ++c) {
          const float oa = ra[30 + c], ob = rb[30 + c];
          if (sightings[ix][c] == 1 && oa > 0.06f) {  // above any spurious strength
            ++single;
            dropped += ob < oa;
          }
          extra |= oa == 0 && ob > 0;
          EXPECT_TRUE(ob <= oa || oa == 0 || ob <= 0.05f) << key << " " << ix << " " << c;
        }
        spurious += extra;
        if (da[ix] > 0.5 && da[ix] < 5) {
          ++depthViews;
          const double rel = db[ix] / da[ix] - 1;
          relSq += rel * rel;
        }
      }
    }
  }
  ASSERT_GT(confusable, 1000);
  ASSERT_GT(single, 1000);
  EXPECT_EQ(nonConfusableChanged, 0);
  EXPECT_NEAR(static_cast<double>(confused) / confusable, 0.3, 0.05);
  EXPECT_NEAR(static_cast<double>(dropped) / single, 0.3, 0.05);
  // A spurious object that lands in an already seen category is invisible here.
  EXPECT_NEAR(static_cast<double>(spurious) / views, 0.15, 0.03);
  EXPECT_NEAR(std::sqrt(relSq / depthViews), 0.09, 0.015);
}

TEST(SemanticRealData, DeterministicPerSeedAndThreadCount) {
  REQUIRE_MP3D(mp3d);
  TempDir dir;
  makeSubsetRoot(mp3d, dir.path, {"GdvgFV5R1Z5", "YmJkqBEsHnH", "8194nk5LbLH", "gZ6f7yhEvPG"});
  SemanticConfig c;
  c.noise = 0.4;
  c.seed = 5;
  const char* previous = std::getenv("WINNAV_THREADS");
  const std::string saved = previous ? previous : "";
  setenv("WINNAV_THREADS", "1", 1);
  const auto one = buildSemanticFeatures(dir.path, c);
  setenv("WINNAV_THREADS", "3", 1);
  const auto three = buildSemanticFeatures(dir.path, c);
  if (previous) {
    setenv("WINNAV_THREADS", saved.c_str(), 1);
  } else {
    unsetenv("WINNAV_THREADS");
  }
  EXPECT_TRUE(sameStores(*one, *three));
  EXPECT_TRUE(sameStores(*one, *buildSemanticFeatures(dir.path, c)));
  SemanticConfig other = c;
  other.seed = 6;
  EXPECT_FALSE(sameStores(*one, *buildSemanticFeatures(dir.path, other)));
  // Noise 0 ignores the seed.
  SemanticConfig oracleA, oracleB;
  oracleB.seed = 99;
  EXPECT_TRUE(sameStores(*buildSemanticFeatures(dir.path, oracleA),
                         *buildSemanticFeatures(dir.path, oracleB)));
  std::vector<std::pair<int32_t, int32_t>> calls;
  buildSemanticFeatures(dir.path, c,
                        [&](int32_t done, int32_t total) { calls.emplace_back(done, total); });
  ASSERT_EQ(calls.size(), 4u);
  EXPECT_EQ(calls.back(), std::make_pair(4, 4));
}

// Flipping the label of a viewpoint that another cannot see leaves the other's features alone.
TEST(SemanticRealData, NeverUsesLabelsOfUnseenViewpoints) {
  REQUIRE_MP3D(mp3d);
  const std::string scan = "8194nk5LbLH";
  const io::ScanConnectivity conn =
      io::loadConnectivity(mp3d / "connectivity" / (scan + "_connectivity.json"));
  // The included viewpoint hidden from the most others.
  size_t target = 0, hiddenFrom = 0;
  for (size_t j = 0; j < conn.viewpoints.size(); ++j) {
    if (!conn.viewpoints[j].included) continue;
    size_t count = 0;
    for (size_t i = 0; i < conn.viewpoints.size(); ++i) {
      count += i != j && conn.viewpoints[i].included && !conn.viewpoints[i].visible[j];
    }
    if (count > hiddenFrom) hiddenFrom = count, target = j;
  }
  ASSERT_GT(hiddenFrom, 0u);
  const std::string flipped = conn.viewpoints[target].id;
  TempDir original, edited;
  makeSubsetRoot(mp3d, original.path, {scan});
  makeSubsetRoot(mp3d, edited.path, {scan}, [&](json& labels) {
    json& entry = labels["pano_info"][scan][flipped];
    const std::string code = entry["label"].get<std::string>() == "b" ? "k" : "b";
    entry["label"] = code;
    entry["label_index"] = labels["label_info"]["label2index"][code];
  });
  const auto before = buildSemanticFeatures(original.path, SemanticConfig{});
  const auto after = buildSemanticFeatures(edited.path, SemanticConfig{});
  int unchanged = 0, changed = 0;
  for (size_t i = 0; i < conn.viewpoints.size(); ++i) {
    if (!conn.viewpoints[i].included) continue;
    const std::string key = featureKey(scan, conn.viewpoints[i].id);
    const bool same = copyFeatures(*before, key) == copyFeatures(*after, key);
    if (i != target && !conn.viewpoints[i].visible[target]) {
      EXPECT_TRUE(same) << conn.viewpoints[i].id << " cannot see " << flipped;
      ++unchanged;
    } else {
      changed += !same;
    }
  }
  EXPECT_EQ(unchanged, static_cast<int>(hiddenFrom));
  EXPECT_GE(changed, 1);  // the flipped viewpoint itself, at least
}

// ---- procedural world ---------------------------------------------------------------------

TEST(SemanticIntegration, ProceduralDepthRoomsAndObjects) {
  TempDir dir;
  world::WorldConfig wc = world::WorldConfig::forHouses(4, 3);
  wc.threads = 2;
  world::generateWorld(dir.path, wc);
  const auto store = buildSemanticFeatures(dir.path, SemanticConfig{});
  const double maxDepth = 10;
  const int dim = semanticDim();
  int wallCases = 0, awayFromDoorCases = 0, mixedViews = 0, objectSlots = 0;
  for (const std::string& scan : io::loadScanList(dir.path / "connectivity" / "scans.txt")) {
    const world::House house = world::readHouse(dir.path / "houses" / (scan + ".json"));
    const io::ScanConnectivity conn =
        io::loadConnectivity(dir.path / "connectivity" / (scan + "_connectivity.json"));
    for (const io::ViewpointRecord& vp : conn.viewpoints) {
      const std::string key = featureKey(scan, vp.id);
      ASSERT_TRUE(store->contains(key));
      const float* f = store->features(key);
      const float* depth = store->depthM(key);
      const auto p = vp.position();
      const auto floor =
          static_cast<int32_t>(std::lround((p[2] - house.cameraHeightM) / house.floorHeightM));
      const int32_t roomId = house.roomAt(p[0], p[1], floor);
      ASSERT_GE(roomId, 0);
      const world::Room& room = house.rooms[static_cast<size_t>(roomId)];
      for (int ix = 0; ix < kNumViews; ++ix) {
        int types = 0;
        for (int k = 0; k < kNumRoomTypes; ++k) types += f[ix * dim + k] > 0;
        mixedViews += types >= 2;
        EXPECT_FLOAT_EQ(depth[ix], depth[ix % 12 + 12]) << "rows share the horizon depth";
        EXPECT_NEAR(f[ix * dim + kSemanticDepthOffset], depth[ix] / maxDepth, 1e-6);
      }
      // Horizon views along the axes: 0° (+y), 90° (+x), 180° (−y), 270° (−x).
      for (int step = 0; step < 4; ++step) {
        const int ix = 12 + 3 * step;
        const double dx = step == 1   ? 1
                          : step == 3 ? -1
                                      : 0,
                     dy = step == 0   ? 1
                          : step == 2 ? -1
                                      : 0;
        const bool verticalWall = dx != 0;
        const double wall = verticalWall ? (dx > 0 ? room.rect.x1 : room.rect.x0)
                                         : (dy > 0 ? room.rect.y1 : room.rect.y0);
        const double wallDist = verticalWall ? std::abs(wall - p[0]) : std::abs(wall - p[1]);
        bool doorOnWall = false, doorAtCrossing = false;
        for (const world::Door& d : house.doors) {
          if ((d.roomA != roomId && d.roomB != roomId) || d.vertical() != verticalWall) continue;
          if (std::abs((verticalWall ? d.x0 : d.y0) - wall) > 1e-3) continue;
          doorOnWall = true;
          const double along = verticalWall ? p[1] : p[0];
          const double lo = verticalWall ? d.y0 : d.x0, hi = verticalWall ? d.y1 : d.x1;
          doorAtCrossing |= along >= lo - 1e-6 && along <= hi + 1e-6;
        }
        if (doorAtCrossing) continue;
        double objectDist = std::numeric_limits<double>::infinity();
        for (const world::Object& o : house.objects) {
          if (o.floor != floor || !o.blocksWalking) continue;
          const world::Rect& r = o.footprint;
          const double across = verticalWall ? p[1] : p[0];
          if (across < (verticalWall ? r.y0 : r.x0) || across > (verticalWall ? r.y1 : r.x1))
            continue;
          const double lo = verticalWall ? r.x0 : r.y0, hi = verticalWall ? r.x1 : r.y1;
          const double here = verticalWall ? p[0] : p[1];
          const double dir = verticalWall ? dx : dy;
          if (dir > 0 && hi >= here) objectDist = std::min(objectDist, std::max(0.0, lo - here));
          if (dir < 0 && lo <= here) objectDist = std::min(objectDist, std::max(0.0, here - hi));
        }
        const double want = std::min({wallDist, objectDist, maxDepth});
        EXPECT_NEAR(depth[ix], want, 1e-4) << key << " view " << ix;
        if (wallDist < objectDist && wallDist < maxDepth) ++wallCases;
        // Facing a wall of its own room that has no door: the view sees only that room.
        if (!doorOnWall) {
          ++awayFromDoorCases;
          EXPECT_EQ(dominantRoom(f + ix * dim), roomTypeIndex(room.type)) << key << " view " << ix;
          EXPECT_NEAR(f[ix * dim + roomTypeIndex(room.type)], 1.0, 1e-6);
        }
      }
      // Objects: the BBox boxes, categories from the house.
      std::vector<double> slots(static_cast<size_t>(kNumViews) * 42, 0.0);
      const json bbox =
          readJson(dir.path / "REVERIE" / "BBox" / (scan + "_" + vp.id + ".json"))[vp.id];
      for (const auto& [objId, o] : bbox.items()) {
        const long long id = std::stoll(objId);
        const auto it = std::find_if(house.objects.begin(), house.objects.end(),
                                     [&](const world::Object& ob) { return ob.objId == id; });
        ASSERT_NE(it, house.objects.end());
        for (size_t k = 0; k < o["visible_pos"].size(); ++k) {
          const auto& box = o["bbox2d"][k];
          double& slot = slots[o["visible_pos"][k].get<size_t>() * 42 + mpcat40Index(it->category)];
          slot =
              std::max(slot, std::min(1.0, box[2].get<double>() * box[3].get<double>() / 307200.0));
        }
      }
      for (int ix = 0; ix < kNumViews; ++ix) {
        for (int c = 0; c < 42; ++c) {
          ASSERT_NEAR(f[ix * dim + kSemanticObjectOffset + c], slots[ix * 42 + c], 1e-6);
          objectSlots += slots[ix * 42 + c] > 0;
        }
      }
    }
  }
  EXPECT_GT(wallCases, 20);
  EXPECT_GT(awayFromDoorCases, 20);
  EXPECT_GT(mixedViews, 20);  // rays through doors see the next room
  EXPECT_GT(objectSlots, 100);
}
