#include "winnav/world/Augment.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <tuple>
#include <unordered_map>

#include "winnav/core/Angles.h"
#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/core/Parallel.h"
#include "winnav/core/Rng.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/graph/NavGraph.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/JsonReader.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::world {
namespace fs = std::filesystem;

namespace {

constexpr double kRoomMarginM = 0.5;
constexpr double kFloorGapM = 2.0;
constexpr double kDoorWidthM = 0.9;
constexpr double kObjectHalfSizeM = 0.3;

struct LabelledNode {
  size_t viewpoint;
  int32_t region;  // region instance in the scan
  std::array<double, 3> position;
};

}  // namespace

DescribedScan describeMatterportScan(const io::ScanConnectivity& scan, const io::RoomLabels& labels,
                                     const std::vector<io::ViewpointObjects>& objects,
                                     const io::ObjectPositions& positions, const io::CategoryMapping* mapping) {
  DescribedScan out;
  out.house.scan = scan.scan;
  const size_t n = scan.viewpoints.size();
  out.steps.assign(n, PathStep{});

  // Rooms: one per labelled region instance, in order of first appearance.
  std::vector<LabelledNode> labelled;
  std::map<int32_t, int32_t> roomOfRegion;
  std::vector<std::vector<size_t>> roomNodes;
  for (size_t v = 0; v < n; ++v) {
    const io::ViewpointRecord& vp = scan.viewpoints[v];
    const io::RoomLabel* label = labels.find(scan.scan, vp.id);
    if (!vp.included || label == nullptr || label->regionIndex < 0 || roomTypeIndex(label->code) < 0) continue;
    labelled.push_back({v, label->regionIndex, vp.position()});
    auto [it, fresh] = roomOfRegion.emplace(label->regionIndex, static_cast<int32_t>(out.house.rooms.size()));
    if (fresh) {
      Room room;
      room.id = it->second;
      room.type = label->code;
      out.house.rooms.push_back(room);
      roomNodes.emplace_back();
    }
    roomNodes[static_cast<size_t>(it->second)].push_back(v);
  }
  WINNAV_CHECK(!labelled.empty(), "scan '", scan.scan, "': no viewpoint has a room label in regions/vp2room_label.json");
  for (size_t v = 0; v < n; ++v) {
    const auto p = scan.viewpoints[v].position();
    out.steps[v] = {p[0], p[1], p[2], -1};
  }
  for (const LabelledNode& l : labelled) out.steps[l.viewpoint].room = roomOfRegion[l.region];
  // Unlabelled included viewpoints: the room of the nearest labelled one.
  for (size_t v = 0; v < n; ++v) {
    if (!scan.viewpoints[v].included || out.steps[v].room >= 0) continue;
    double best = 1e300;
    for (const LabelledNode& l : labelled) {
      const double d = std::hypot(out.steps[v].x - l.position[0], out.steps[v].y - l.position[1],
                                  2.0 * (out.steps[v].z - l.position[2]));
      if (d < best) best = d, out.steps[v].room = roomOfRegion[l.region];
    }
  }

  // Rectangles and heights; floors from the sorted room heights.
  std::vector<double> roomZ(out.house.rooms.size());
  for (size_t r = 0; r < out.house.rooms.size(); ++r) {
    Rect box{1e300, 1e300, -1e300, -1e300};
    std::vector<double> zs;
    for (const size_t v : roomNodes[r]) {
      box.x0 = std::min(box.x0, out.steps[v].x), box.x1 = std::max(box.x1, out.steps[v].x);
      box.y0 = std::min(box.y0, out.steps[v].y), box.y1 = std::max(box.y1, out.steps[v].y);
      zs.push_back(out.steps[v].z);
    }
    std::nth_element(zs.begin(), zs.begin() + static_cast<std::ptrdiff_t>(zs.size() / 2), zs.end());
    roomZ[r] = zs[zs.size() / 2];
    out.house.rooms[r].rect = {box.x0 - kRoomMarginM, box.y0 - kRoomMarginM, box.x1 + kRoomMarginM,
                               box.y1 + kRoomMarginM};
  }
  std::vector<size_t> byHeight(out.house.rooms.size());
  for (size_t r = 0; r < byHeight.size(); ++r) byHeight[r] = r;
  std::sort(byHeight.begin(), byHeight.end(), [&](size_t a, size_t b) { return roomZ[a] < roomZ[b]; });
  int32_t floor = 0;
  std::vector<double> floorCameraZ{roomZ[byHeight[0]]};
  for (size_t k = 0; k < byHeight.size(); ++k) {
    if (k > 0 && roomZ[byHeight[k]] - roomZ[byHeight[k - 1]] > kFloorGapM) {
      ++floor;
      floorCameraZ.push_back(roomZ[byHeight[k]]);
    }
    out.house.rooms[byHeight[k]].floor = floor;
  }
  out.house.numFloors = floor + 1;
  if (out.house.numFloors > 1) {
    out.house.floorHeightM = (floorCameraZ.back() - floorCameraZ.front()) / (out.house.numFloors - 1);
  }

  // Doors: where a navigable edge joins two rooms of one floor.
  std::set<std::pair<int32_t, int32_t>> joined;
  for (size_t a = 0; a < n; ++a) {
    if (!scan.viewpoints[a].included) continue;
    for (size_t b = a + 1; b < n; ++b) {
      if (!scan.viewpoints[a].unobstructed[b] || !scan.viewpoints[b].included) continue;
      const int32_t ra = out.steps[a].room, rb = out.steps[b].room;
      if (ra == rb || out.house.rooms[ra].floor != out.house.rooms[rb].floor) continue;
      if (!joined.insert({std::min(ra, rb), std::max(ra, rb)}).second) continue;
      Door d;
      d.id = static_cast<int32_t>(out.house.doors.size());
      d.roomA = std::min(ra, rb), d.roomB = std::max(ra, rb);
      d.floor = out.house.rooms[ra].floor;
      const double mx = 0.5 * (out.steps[a].x + out.steps[b].x), my = 0.5 * (out.steps[a].y + out.steps[b].y);
      const double h = 0.5 * kDoorWidthM;
      if (std::abs(out.steps[b].x - out.steps[a].x) > std::abs(out.steps[b].y - out.steps[a].y)) {
        d.x0 = d.x1 = mx, d.y0 = my - h, d.y1 = my + h;  // walking along x crosses a wall along y
      } else {
        d.y0 = d.y1 = my, d.x0 = mx - h, d.x1 = mx + h;
      }
      out.house.doors.push_back(d);
    }
  }

  // Objects: REVERIE's, in the room of the nearest viewpoint that sees them.
  const auto scanPositions = positions.find(scan.scan);
  std::unordered_map<std::string, size_t> indexOf;
  for (size_t v = 0; v < n; ++v) indexOf[scan.viewpoints[v].id] = v;
  struct Seen {
    std::string name;
    std::vector<size_t> from;
  };
  std::map<int64_t, Seen> seen;
  for (const io::ViewpointObjects& record : objects) {
    if (record.scan != scan.scan) continue;
    const auto it = indexOf.find(record.viewpoint);
    if (it == indexOf.end() || out.steps[it->second].room < 0) continue;
    for (const io::BBoxObject& o : record.objects) {
      Seen& s = seen[o.objId];
      s.name = o.name;
      s.from.push_back(it->second);
    }
  }
  for (const auto& [objId, s] : seen) {
    if (scanPositions == positions.end()) break;
    const auto p = scanPositions->second.find(objId);
    if (p == scanPositions->second.end()) continue;
    const auto& [x, y, z] = p->second;
    size_t nearest = s.from.front();
    double best = 1e300;
    for (const size_t v : s.from) {
      const double d = std::hypot(out.steps[v].x - x, out.steps[v].y - y, out.steps[v].z - z);
      if (d < best) best = d, nearest = v;
    }
    Object o;
    o.objId = objId;
    o.name = s.name;
    const int32_t category = mapping != nullptr ? mapping->find(s.name) : -1;
    o.category = category >= 0 ? mpcat40Names()[static_cast<size_t>(category)] : "";
    o.room = out.steps[nearest].room;
    o.floor = out.house.rooms[static_cast<size_t>(o.room)].floor;
    o.footprint = {x - kObjectHalfSizeM, y - kObjectHalfSizeM, x + kObjectHalfSizeM, y + kObjectHalfSizeM};
    // Heights above the room's floor: its viewpoints stand a camera height above it.
    const double floorZ = out.steps[nearest].z - scan.viewpoints[nearest].heightM;
    o.z0 = z - floorZ - kObjectHalfSizeM;
    o.z1 = z - floorZ + kObjectHalfSizeM;
    o.blocksWalking = false;
    out.house.objects.push_back(std::move(o));
  }
  return out;
}

namespace {

// The scans of `train` (the root's train split of the task) that no val_unseen or test split
// of either task uses, sorted.
std::vector<std::string> trainScans(const io::DatasetPaths& paths, const std::vector<io::EpisodeRecord>& train) {
  std::set<std::string> scans, held;
  for (const io::EpisodeRecord& r : train) scans.insert(r.scan);
  for (const io::Task task : {io::Task::kR2R, io::Task::kReverie}) {
    for (const char* split : {"val_unseen", "test"}) {
      const fs::path file = paths.episodes(task, split);
      if (!fs::exists(file)) continue;
      for (const io::EpisodeRecord& r : io::loadEpisodes(task, file)) held.insert(r.scan);
    }
  }
  std::vector<std::string> out;
  for (const std::string& s : scans)
    if (!held.count(s)) out.push_back(s);
  return out;
}

// Shares of `total` proportional to `weights` (largest remainders), summing to total.
std::vector<int64_t> shares(int64_t total, const std::vector<double>& weights) {
  double sum = 0;
  for (double w : weights) sum += w;
  std::vector<int64_t> out(weights.size());
  std::vector<std::pair<double, size_t>> remainders;
  int64_t given = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    const double exact = static_cast<double>(total) * weights[i] / sum;
    out[i] = static_cast<int64_t>(std::floor(exact));
    given += out[i];
    remainders.push_back({exact - static_cast<double>(out[i]), i});
  }
  std::stable_sort(remainders.begin(), remainders.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (size_t k = 0; given < total; ++k, ++given) ++out[remainders[k % remainders.size()].second];
  return out;
}

struct ScanPaths {
  std::vector<io::EpisodeRecord> records;
  int64_t words = 0;
};

int64_t wordCount(const std::string& text) { return static_cast<int64_t>(std::count(text.begin(), text.end(), ' ')) + 1; }

using TakenItems = std::set<std::tuple<std::string, std::string, std::string>>;

// R2R paths of one scan: shortest paths of R2R's shape between random viewpoints, described
// step by step. `taken` holds the split's (scan, start, goal) triples, left to R2R.
void sampleRoutes(const io::ScanConnectivity& sc, const DescribedScan& described, const graph::NavGraph& g,
                  const TakenItems& taken, int64_t want, int32_t instructions, Rng& rng, ScanPaths& mine) {
  std::unordered_map<std::string, size_t> record;
  for (size_t v = 0; v < sc.viewpoints.size(); ++v) record[sc.viewpoints[v].id] = v;
  std::set<std::pair<graph::NodeId, graph::NodeId>> used;
  const int32_t nodes = g.numNodes();
  for (int64_t tries = 0; tries < 200 * want + 1000 && static_cast<int64_t>(mine.records.size()) < want; ++tries) {
    const auto s = static_cast<graph::NodeId>(rng.uniformInt(0, nodes - 1));
    const auto t = static_cast<graph::NodeId>(rng.uniformInt(0, nodes - 1));
    if (s == t || used.count({s, t})) continue;
    const std::vector<graph::NodeId> path = g.shortestPath(s, t);
    if (!isR2RPathShape(g, path)) continue;
    if (taken.count({sc.scan, g.viewpointId(s), g.viewpointId(t)})) continue;
    used.insert({s, t});
    std::vector<PathStep> steps;
    io::EpisodeRecord r;
    r.scan = sc.scan;
    for (const graph::NodeId node : path) {
      r.path.push_back(g.viewpointId(node));
      steps.push_back(described.steps[record.at(g.viewpointId(node))]);
    }
    r.headingRad = rng.uniform() * kTwoPi;
    r.distanceM = g.distanceM(s, t);
    for (const Instruction& i :
         describePath(described.house, joinSameTypeRooms(described.house, steps), r.headingRad, instructions, rng)) {
      r.instructions.push_back(i.text);
      mine.words += wordCount(i.text);
    }
    mine.records.push_back(std::move(r));
  }
}

// REVERIE items of one scan: a goal object (not a door) that some viewpoint sees, a start, and
// the shortest path to the nearest viewpoint that sees the object (so no earlier step sees it)
// of 5–7 viewpoints and 5–20 m, the shape of REVERIE's own paths. `taken` holds the split's
// (scan, start, objId) triples, left to REVERIE.
void sampleRemoteObjects(const DescribedScan& described, const graph::NavGraph& g,
                         const std::vector<io::ViewpointObjects>& seen, const TakenItems& taken, int64_t want,
                         int32_t instructions, Rng& rng, ScanPaths& mine) {
  std::map<int64_t, std::vector<graph::NodeId>> seenFrom;
  for (const io::ViewpointObjects& record : seen) {
    const std::optional<graph::NodeId> node = g.find(record.viewpoint);
    if (!node) continue;
    for (const io::BBoxObject& o : record.objects) {
      if (!o.visibleViews.empty()) seenFrom[o.objId].push_back(*node);  // as sim::ObjectIndex's success set
    }
  }
  std::map<int64_t, const Object*> goals;
  for (const Object& o : described.house.objects) {
    if (o.room < 0 || o.category == "door" || o.name == "door" || !seenFrom.count(o.objId)) continue;
    goals.emplace(o.objId, &o);
  }
  if (goals.empty()) return;
  std::vector<int64_t> ids;
  for (const auto& [id, object] : goals) ids.push_back(id);
  std::set<std::pair<graph::NodeId, int64_t>> used;
  const int32_t nodes = g.numNodes();
  for (int64_t tries = 0; tries < 200 * want + 1000 && static_cast<int64_t>(mine.records.size()) < want; ++tries) {
    const int64_t objId = ids[static_cast<size_t>(rng.uniformInt(0, static_cast<int64_t>(ids.size()) - 1))];
    const auto s = static_cast<graph::NodeId>(rng.uniformInt(0, nodes - 1));
    if (used.count({s, objId})) continue;
    graph::NodeId goal = graph::kInvalidNode;
    double best = std::numeric_limits<double>::infinity();
    for (const graph::NodeId n : seenFrom.at(objId)) {
      const double d = g.distanceM(s, n);
      if (d < best) best = d, goal = n;
    }
    if (goal == graph::kInvalidNode || goal == s) continue;
    const std::vector<graph::NodeId> path = g.shortestPath(s, goal);
    if (path.size() < 5 || !isR2RPathShape(g, path)) continue;
    if (taken.count({g.scan(), g.viewpointId(s), std::to_string(objId)})) continue;
    used.insert({s, objId});
    io::EpisodeRecord r;
    r.scan = g.scan();
    for (const graph::NodeId node : path) r.path.push_back(g.viewpointId(node));
    r.headingRad = rng.uniform() * kTwoPi;
    r.distanceM = best;
    r.objId = objId;
    for (int32_t k = 0; k < instructions; ++k) {
      const Instruction i = describeRemoteObject(described.house, *goals.at(objId), rng);
      r.instructions.push_back(i.text);
      mine.words += wordCount(i.text);
    }
    mine.records.push_back(std::move(r));
  }
}

}  // namespace

AugmentReport writeAugmented(const fs::path& root, const AugmentConfig& config, const fs::path& out,
                             const std::function<void(int32_t, int32_t)>& progress) {
  config.validate();
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  AugmentReport report;
  const bool reverie = config.task == io::Task::kReverie;
  const fs::path trainFile = paths.episodes(config.task, "train");
  const std::vector<io::EpisodeRecord> train = io::loadEpisodes(config.task, trainFile);
  report.scans = trainScans(paths, train);
  WINNAV_CHECK(!report.scans.empty(), trainFile.string(), ": no train scan that val_unseen and test leave out");
  const io::RoomLabels labels = io::loadRoomLabels(paths.roomLabels());
  auto houseFile = [&](const std::string& scan) { return root / "houses" / (scan + ".json"); };
  bool anyMatterport = false;
  for (const std::string& s : report.scans) anyMatterport |= !fs::exists(houseFile(s));
  std::optional<io::ObjectPositions> positions;
  std::optional<io::CategoryMapping> mapping;
  // BBox records: of the Matterport3D scans (their objects), of every scan for REVERIE items.
  std::map<std::string, std::vector<io::ViewpointObjects>> objectsOf;
  if (reverie) {
    WINNAV_CHECK(fs::exists(paths.bboxDir()), paths.bboxDir().string(),
                 ": no such folder (augment --task reverie needs the REVERIE BBox files)");
  }
  if (anyMatterport || reverie) {
    std::vector<std::string> described;
    for (const std::string& s : report.scans)
      if (reverie || !fs::exists(houseFile(s))) described.push_back(s);
    if (fs::exists(paths.bboxDir())) {
      for (io::ViewpointObjects& v : io::loadBBoxDir(paths.bboxDir(), described)) objectsOf[v.scan].push_back(std::move(v));
    }
  }
  if (anyMatterport) {
    positions = fs::exists(paths.objectPositions()) ? io::loadObjectPositions(paths.objectPositions())
                                                    : io::ObjectPositions{};
    const fs::path mappingFile = root / "metadata" / "category_mapping.tsv";
    if (fs::exists(mappingFile)) mapping = io::CategoryMapping::load(mappingFile);
  }
  // The split's own (scan, start, goal viewpoint) triples, for REVERIE (scan, start, objId), are
  // left to it.
  TakenItems taken;
  for (const io::EpisodeRecord& r : train) {
    taken.insert({r.scan, r.path.front(), reverie && r.objId ? std::to_string(*r.objId) : r.path.back()});
  }

  std::vector<io::ScanConnectivity> scans;
  std::vector<double> sizes;
  for (const std::string& s : report.scans) {
    scans.push_back(io::loadConnectivity(paths.connectivity(s)));
    double included = 0;
    for (const auto& vp : scans.back().viewpoints) included += vp.included ? 1 : 0;
    sizes.push_back(included);
  }
  const std::vector<int64_t> quota = shares(config.paths, sizes);
  const auto total = static_cast<int32_t>(scans.size());
  std::vector<ScanPaths> perScan(scans.size());
  std::mutex mutex;
  int32_t done = 0;
  parallelFor(
      total,
      [&](int64_t index) {
        const io::ScanConnectivity& sc = scans[static_cast<size_t>(index)];
        DescribedScan described;
        if (fs::exists(houseFile(sc.scan))) {
          described.house = readHouse(houseFile(sc.scan));
          for (const io::ViewpointRecord& vp : sc.viewpoints) {
            const io::RoomLabel* label = labels.find(sc.scan, vp.id);
            WINNAV_CHECK(!vp.included || (label != nullptr && label->regionIndex >= 0 &&
                                          label->regionIndex < static_cast<int32_t>(described.house.rooms.size())),
                         paths.roomLabels().string(), ": scan '", sc.scan, "' viewpoint '", vp.id,
                         "': no region_index of a room in ", houseFile(sc.scan).string());
            const auto p = vp.position();
            described.steps.push_back({p[0], p[1], p[2], label != nullptr ? label->regionIndex : -1});
          }
        } else {
          const auto objects = objectsOf.find(sc.scan);
          described = describeMatterportScan(sc, labels, objects != objectsOf.end() ? objects->second : std::vector<io::ViewpointObjects>{},
                                             *positions, mapping ? &*mapping : nullptr);
        }
        const graph::NavGraph g = graph::NavGraph::build(sc);
        Rng rng = Rng::forItem(config.seed, static_cast<uint64_t>(index));
        const int64_t want = quota[static_cast<size_t>(index)];
        ScanPaths& mine = perScan[static_cast<size_t>(index)];
        if (!reverie) {
          sampleRoutes(sc, described, g, taken, want, config.instructions, rng, mine);
        } else if (const auto seen = objectsOf.find(sc.scan); seen != objectsOf.end()) {
          sampleRemoteObjects(described, g, seen->second, taken, want, config.instructions, rng, mine);
        }
        if (progress) {
          const std::lock_guard<std::mutex> lock(mutex);
          progress(++done, total);
        }
      },
      config.threads);

  io::Json file = io::Json::array();
  int64_t pathId = kAugmentPathIdBase;
  for (const ScanPaths& s : perScan) {
    for (const io::EpisodeRecord& r : s.records) {
      io::Json entry = {{"path_id", pathId},
                        {"scan", r.scan},
                        {"path", r.path},
                        {"heading", r.headingRad},
                        {"distance", *r.distanceM},
                        {"instructions", r.instructions}};
      if (r.objId) {  // REVERIE v2: the id joins the path and its goal object
        entry["id"] = std::to_string(pathId) + "_" + std::to_string(*r.objId);
        entry["objId"] = *r.objId;
      }
      file.push_back(std::move(entry));
      ++pathId;
      ++report.paths;
      report.instructions += static_cast<int64_t>(r.instructions.size());
      if (report.examples.size() < 3) report.examples.push_back({r.scan, r.instructions.front()});
    }
    report.words += s.words;
  }
  writeFileAtomically(out, file.dump() + "\n");
  return report;
}

}  // namespace winnav::world
