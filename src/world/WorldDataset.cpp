#include "winnav/world/WorldDataset.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <set>

#include "winnav/core/Angles.h"
#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/core/Parallel.h"
#include "winnav/core/Rng.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/graph/NavGraph.h"
#include "winnav/io/JsonReader.h"
#include "winnav/world/Instructions.h"

namespace winnav::world {

using io::Json;

WorldConfig WorldConfig::forHouses(int32_t numHouses, uint64_t seed) {
  WorldConfig c;
  c.seed = seed;
  WINNAV_CHECK(numHouses >= 3, "--houses must be at least 3 (one per split), got ", numHouses);
  c.numTrain = std::max(1, static_cast<int32_t>(std::lround(0.75 * numHouses)));
  c.numValUnseen = std::max(1, (numHouses - c.numTrain) / 2);
  c.numTest = std::max(1, numHouses - c.numTrain - c.numValUnseen);
  c.numTrain = numHouses - c.numValUnseen - c.numTest;
  return c;
}

void WorldConfig::validate() const {
  validateFields(*this, "world");
  WINNAV_CHECK(int64_t{numTrain} + numValUnseen + numTest <= 999, "world: at most 999 houses, got ",
               int64_t{numTrain} + numValUnseen + numTest);
  generator.validate();
  renderConfig.validate();
  scene.validate();
}

std::string houseSplit(const WorldConfig& config, int32_t index) {
  if (index < config.numTrain) return "train";
  if (index < config.numTrain + config.numValUnseen) return "val_unseen";
  return "test";
}

std::pair<House, Scene> generateValidHouse(const WorldConfig& config, int32_t index,
                                           int32_t* attempts) {
  constexpr int32_t kMaxAttempts = 50;
  for (int32_t attempt = 0; attempt < kMaxAttempts; ++attempt) {
    House house = generateHouse(config.seed, index, attempt, config.generator);
    Scene scene = buildScene(house, config.scene);
    if (scene.connected && scene.roomsWithoutViewpoint.empty() && scene.viewpoints.size() >= 6) {
      if (attempts != nullptr) *attempts = attempt + 1;
      return {std::move(house), std::move(scene)};
    }
  }
  fail("world: house ", index, " of seed ", config.seed, " failed its checks ", kMaxAttempts,
       " times (disconnected graph or rooms without viewpoints)");
}

bool isR2RPathShape(const graph::NavGraph& g, const std::vector<graph::NodeId>& path) {
  if (path.size() < 4 || path.size() > 7) return false;
  const double d = g.distanceM(path.front(), path.back());
  return d >= 5.0 && d <= 20.0;
}

namespace {

struct R2REpisode {
  int64_t pathId = 0;
  std::vector<graph::NodeId> path;
  double headingRad = 0;
  double distanceM = 0;
  std::vector<std::string> instructions;
};

struct ReverieEpisode {
  int64_t pathId = 0;
  int64_t objId = 0;
  std::vector<graph::NodeId> path;
  double headingRad = 0;
  std::vector<std::string> instructions;
};

// Everything one house contributes to the dataset, computed independently of other houses.
struct HouseOutput {
  House house;
  Scene scene;
  std::string split;
  int32_t attempts = 1;
  std::vector<std::vector<io::BBoxObject>> objects;  // per viewpoint
  std::map<std::string, std::vector<R2REpisode>> r2r;  // split → episodes
  std::map<std::string, std::vector<ReverieEpisode>> reverie;
};

std::vector<PathStep> stepsOf(const House& house, const Scene& scene,
                              const std::vector<graph::NodeId>& path) {
  std::vector<PathStep> steps;
  for (const graph::NodeId n : path) {
    const SceneViewpoint& v = scene.viewpoints[n];
    steps.push_back({v.x, v.y, v.z, v.room});
  }
  return joinSameTypeRooms(house, std::move(steps));
}

std::vector<std::string> texts(const std::vector<Instruction>& instructions) {
  std::vector<std::string> out;
  for (const auto& i : instructions) out.push_back(i.text);
  return out;
}

void sampleR2R(const HouseOutput& out, const graph::NavGraph& g, int32_t count, int64_t firstId,
               Rng& rng, std::set<std::pair<int32_t, int32_t>>& used,
               std::vector<R2REpisode>& episodes) {
  const int32_t n = g.numNodes();
  for (int32_t tries = 0; tries < 4000 && static_cast<int32_t>(episodes.size()) < count; ++tries) {
    const auto s = static_cast<graph::NodeId>(rng.uniformInt(0, n - 1));
    const auto t = static_cast<graph::NodeId>(rng.uniformInt(0, n - 1));
    if (s == t || used.count({s, t})) continue;
    const auto path = g.shortestPath(s, t);
    if (!isR2RPathShape(g, path)) continue;
    used.insert({s, t});
    R2REpisode ep;
    ep.pathId = firstId + static_cast<int64_t>(episodes.size());
    ep.path = path;
    ep.headingRad = rng.uniform() * kTwoPi;
    ep.distanceM = g.distanceM(s, t);
    ep.instructions = texts(describePath(out.house, stepsOf(out.house, out.scene, path), ep.headingRad, 3, rng));
    episodes.push_back(std::move(ep));
  }
}

void sampleReverie(const HouseOutput& out, const graph::NavGraph& g, int32_t count,
                   int64_t firstId, Rng& rng, std::set<std::pair<int32_t, int64_t>>& used,
                   std::vector<ReverieEpisode>& episodes) {
  // Goal candidates: objects some viewpoint sees (door leaves are not errands).
  std::map<int64_t, std::vector<graph::NodeId>> seenFrom;
  for (size_t v = 0; v < out.objects.size(); ++v) {
    for (const auto& o : out.objects[v]) seenFrom[o.objId].push_back(static_cast<graph::NodeId>(v));
  }
  std::vector<int64_t> goals;
  for (const auto& [id, nodes] : seenFrom) {
    if (out.house.objects[static_cast<size_t>(id)].category != "door") goals.push_back(id);
  }
  if (goals.empty()) return;
  const int32_t n = g.numNodes();
  for (int32_t tries = 0; tries < 4000 && static_cast<int32_t>(episodes.size()) < count; ++tries) {
    const int64_t obj = goals[static_cast<size_t>(rng.uniformInt(0, static_cast<int64_t>(goals.size()) - 1))];
    const auto& nodes = seenFrom[obj];
    const graph::NodeId goal = nodes[static_cast<size_t>(rng.uniformInt(0, static_cast<int64_t>(nodes.size()) - 1))];
    const auto s = static_cast<graph::NodeId>(rng.uniformInt(0, n - 1));
    if (used.count({s, obj})) continue;
    const auto path = g.shortestPath(s, goal);
    if (!isR2RPathShape(g, path)) continue;
    used.insert({s, obj});
    ReverieEpisode ep;
    ep.pathId = firstId + static_cast<int64_t>(episodes.size());
    ep.objId = obj;
    ep.path = path;
    ep.headingRad = rng.uniform() * kTwoPi;
    const Object& target = out.house.objects[static_cast<size_t>(obj)];
    for (int k = 0; k < 3; ++k) ep.instructions.push_back(describeRemoteObject(out.house, target, rng).text);
    episodes.push_back(std::move(ep));
  }
}

HouseOutput buildHouse(const WorldConfig& config, int32_t index) {
  HouseOutput out;
  std::tie(out.house, out.scene) = generateValidHouse(config, index, &out.attempts);
  out.split = houseSplit(config, index);
  const graph::NavGraph g = graph::NavGraph::build(out.scene.connectivity);
  for (const SceneViewpoint& vp : out.scene.viewpoints) {
    out.objects.push_back(objectsSeenFrom(out.house, vp, config.scene));
  }
  Rng rng = Rng::forItem(config.seed ^ 0x5EEDE915u, static_cast<uint64_t>(index));
  const int64_t base = static_cast<int64_t>(index) * 1000;
  std::set<std::pair<int32_t, int32_t>> usedPairs;
  std::set<std::pair<int32_t, int64_t>> usedItems;
  sampleR2R(out, g, config.r2rPathsPerHouse, base, rng, usedPairs, out.r2r[out.split]);
  sampleReverie(out, g, config.reveriePerHouse, base + 500, rng, usedItems, out.reverie[out.split]);
  if (out.split == "train") {
    sampleR2R(out, g, config.valSeenPathsPerHouse, base + 400, rng, usedPairs, out.r2r["val_seen"]);
    sampleReverie(out, g, config.reverieValSeenPerHouse, base + 900, rng, usedItems,
                  out.reverie["val_seen"]);
  }
  return out;
}

void writeJson(const Json& doc, const std::filesystem::path& file, int indent = -1) {
  writeFileAtomically(file, doc.dump(indent) + '\n');
}

std::string fixedString(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

// The label table of the real vp2room_label.json (Matterport3D region codes).
Json labelInfo() {
  const auto& codes = roomTypeCodes();
  Json names = Json::object(), l2i = Json::object(), i2l = Json::object();
  for (int i = 0; i < kNumRoomTypes; ++i) {
    const std::string& code = codes[static_cast<size_t>(i)];
    names[code] = roomTypeName(code);
    l2i[code] = i;
    i2l[std::to_string(i)] = code;
  }
  return {{"label_name", names}, {"label2index", l2i}, {"index2label", i2l}};
}

}  // namespace

WorldSummary generateWorld(const std::filesystem::path& root, const WorldConfig& config,
                           const std::function<void(int32_t, int32_t)>& progress, bool replace) {
  config.validate();
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(root, ec)) {
    WINNAV_CHECK(fs::is_directory(root, ec), root.string(), ": exists and is not a directory");
    const bool empty = fs::directory_iterator(root) == fs::directory_iterator();
    const bool earlierWorld = fs::exists(root / "world.json");
    WINNAV_CHECK(empty || earlierWorld, root.string(),
                 ": folder is not empty and holds no earlier winnav world (world.json); "
                 "refusing to write into it");
    WINNAV_CHECK(empty || replace, root.string(),
                 ": holds an earlier world; refusing to write over it (its scans, features and knowledge "
                 "would stay beside the new ones): give --force to clear it first, or another --out");
    if (!empty) {
      for (const fs::directory_entry& e : fs::directory_iterator(root)) fs::remove_all(e.path());
    }
  }
  for (const char* sub : {"connectivity", "R2R", "REVERIE/BBox", "regions", "houses"}) {
    fs::create_directories(root / sub, ec);
    WINNAV_CHECK(!ec, (root / sub).string(), ": cannot create folder: ", ec.message());
  }
  const int32_t total = config.numTrain + config.numValUnseen + config.numTest;
  std::vector<HouseOutput> houses(static_cast<size_t>(total));
  std::mutex progressMutex;
  int32_t done = 0;
  parallelFor(
      total,
      [&](int64_t i) {
        houses[static_cast<size_t>(i)] = buildHouse(config, static_cast<int32_t>(i));
        if (config.render) {
          const HouseOutput& h = houses[static_cast<size_t>(i)];
          RenderConfig rc = config.renderConfig;
          rc.threads = 1;  // houses are the parallel unit here
          const Renderer renderer(h.house, rc);
          fs::create_directories(root / "renders" / h.house.scan);
          std::vector<ViewImage> views;
          for (const SceneViewpoint& vp : h.scene.viewpoints) {
            renderer.renderPanorama(vp.x, vp.y, vp.z, views);
            writePanoramaStrip(views, root / "renders" / h.house.scan / (vp.id + ".png"));
          }
        }
        std::lock_guard<std::mutex> lock(progressMutex);
        ++done;
        if (progress) progress(done, total);
      },
      config.threads);

  WorldSummary summary;
  summary.numHouses = total;
  std::vector<std::string> scans;
  Json panoInfo = Json::object(), objpos = Json::object();
  std::map<std::string, Json> r2r, reverie;
  for (const char* split : {"train", "val_seen", "val_unseen", "test"}) {
    r2r[split] = Json::array();
    reverie[split] = Json::array();
    summary.splits[split] = {};
  }
  for (const HouseOutput& h : houses) {
    const std::string& scan = h.house.scan;
    scans.push_back(scan);
    summary.redrawnHouses += h.attempts > 1;
    summary.numViewpoints += static_cast<int64_t>(h.scene.viewpoints.size());
    summary.numRooms += static_cast<int64_t>(h.house.rooms.size());
    summary.numObjects += static_cast<int64_t>(h.house.objects.size());
    for (const auto& vp : h.scene.connectivity.viewpoints) {
      for (const uint8_t u : vp.unobstructed) summary.numEdges += u;
    }
    io::writeConnectivity(h.scene.connectivity, root / "connectivity" / (scan + "_connectivity.json"));
    writeHouse(h.house, root / "houses" / (scan + ".json"));
    Json& labels = panoInfo[scan];
    for (size_t v = 0; v < h.scene.viewpoints.size(); ++v) {
      const SceneViewpoint& vp = h.scene.viewpoints[v];
      const Room& room = h.house.rooms[static_cast<size_t>(vp.room)];
      static const Json labelIndex = labelInfo()["label2index"];
      const int index = labelIndex.value(room.type, 24);
      labels[vp.id] = {{"name", vp.id},
                       {"panorama_index", std::to_string(v)},
                       {"region_index", std::to_string(vp.room)},
                       {"position", {fixedString(vp.x), fixedString(vp.y), fixedString(vp.z)}},
                       {"label", room.type},
                       {"label_info", roomTypeName(room.type)},
                       {"label_index", index},
                       {"region_label", room.type},
                       {"region_label_info", roomTypeName(room.type)},
                       {"region_label_index", index}};
      Json objects = Json::object();
      for (const io::BBoxObject& o : h.objects[v]) {
        Json boxes = Json::array();
        for (const auto& b : o.boxesPx) boxes.push_back({b[0], b[1], b[2], b[3]});
        objects[std::to_string(o.objId)] = {{"name", o.name},
                                            {"visible_pos", o.visibleViews},
                                            {"bbox2d", boxes}};
      }
      writeJson({{vp.id, objects}}, root / "REVERIE" / "BBox" / (scan + "_" + vp.id + ".json"));
    }
    Json& positions = objpos[scan];
    positions = Json::object();
    for (const Object& o : h.house.objects) {
      positions[std::to_string(o.objId)] = {o.footprint.centerX(), o.footprint.centerY(),
                                            h.house.floorZ(o.floor) + 0.5 * (o.z0 + o.z1)};
    }
    auto ids = [&](const std::vector<graph::NodeId>& path, bool startOnly) {
      Json out = Json::array();
      for (size_t k = 0; k < (startOnly ? 1 : path.size()); ++k) out.push_back(h.scene.viewpoints[path[k]].id);
      return out;
    };
    for (const auto& [split, episodes] : h.r2r) {
      const bool test = split == "test";
      for (const R2REpisode& ep : episodes) {
        Json e = {{"scan", scan}, {"path_id", ep.pathId}, {"path", ids(ep.path, test)},
                  {"heading", ep.headingRad}, {"instructions", ep.instructions}};
        if (!test) e["distance"] = ep.distanceM;
        r2r[split].push_back(std::move(e));
        ++summary.splits[split].r2rPaths;
      }
    }
    for (const auto& [split, episodes] : h.reverie) {
      const bool test = split == "test";
      for (const ReverieEpisode& ep : episodes) {
        Json e = {{"id", std::to_string(ep.pathId) + "_" + std::to_string(ep.objId)},
                  {"scan", scan}, {"path", ids(ep.path, test)}, {"heading", ep.headingRad},
                  {"instructions", ep.instructions}};
        if (!test) {
          e["path_id"] = ep.pathId;
          e["objId"] = ep.objId;
        }
        reverie[split].push_back(std::move(e));
        ++summary.splits[split].reverieItems;
      }
    }
  }
  summary.numEdges /= 2;
  {
    std::string list;
    for (const auto& s : scans) list += s + '\n';
    writeFileAtomically(root / "connectivity" / "scans.txt", list);
  }
  writeJson({{"label_info", labelInfo()}, {"pano_info", panoInfo}}, root / "regions" / "vp2room_label.json");
  writeJson(objpos, root / "REVERIE" / "objpos.json");
  for (const auto& [split, doc] : r2r) writeJson(doc, root / "R2R" / ("R2R_" + split + ".json"));
  for (const auto& [split, doc] : reverie) writeJson(doc, root / "REVERIE" / ("REVERIE_" + split + ".json"));
  Json splits = Json::object();
  for (const auto& [name, c] : summary.splits) splits[name] = {{"r2rPaths", c.r2rPaths}, {"reverieItems", c.reverieItems}};
  writeJson({{"generator", "winnav procedural houses v1"},
             {"seed", config.seed},
             {"houses", {{"train", config.numTrain}, {"val_unseen", config.numValUnseen}, {"test", config.numTest}}},
             {"r2rPathsPerHouse", config.r2rPathsPerHouse},
             {"valSeenPathsPerHouse", config.valSeenPathsPerHouse},
             {"reveriePerHouse", config.reveriePerHouse},
             {"reverieValSeenPerHouse", config.reverieValSeenPerHouse},
             {"numViewpoints", summary.numViewpoints},
             {"numEdges", summary.numEdges},
             {"splits", splits}},
            root / "world.json", 1);
  return summary;
}

}  // namespace winnav::world
