#include "winnav/knowledge/LabelKnowledge.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "winnav/core/Angles.h"
#include "winnav/core/Error.h"
#include "winnav/core/Parallel.h"
#include "winnav/graph/NavGraph.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/RoomLabels.h"

namespace winnav::knowledge {

namespace {

struct PairFlags {
  bool connected = false, navigable = false, visible = false;
};

SceneKnowledge buildScene(const graph::NavGraph& g, const std::string& scan,
                          const std::unordered_map<std::string, io::RoomLabel>& labels) {
  const int32_t n = g.numNodes();
  // Region instance → its included nodes (std::map: rooms numbered by increasing region).
  std::map<int32_t, std::vector<graph::NodeId>> regions;
  for (graph::NodeId v = 0; v < n; ++v) {
    const auto it = labels.find(g.viewpointId(v));
    if (it == labels.end() || it->second.regionIndex < 0) continue;
    regions[it->second.regionIndex].push_back(v);
  }
  SceneKnowledge scene;
  scene.scan = scan;
  std::vector<int32_t> roomOf(static_cast<size_t>(n), -1);
  for (const auto& [region, nodes] : regions) {
    KnowledgeRoom room;
    room.id = static_cast<int32_t>(scene.rooms.size());
    room.regionIndex = region;
    double cx = 0, cy = 0, cz = 0;
    std::map<std::string, int32_t> votes;
    for (graph::NodeId v : nodes) {
      const graph::Vec3& p = g.position(v);
      cx += p.x, cy += p.y, cz += p.z;
      ++votes[labels.at(g.viewpointId(v)).code];
      roomOf[v] = room.id;
    }
    const double inv = 1.0 / static_cast<double>(nodes.size());
    const graph::Vec3 centroid{cx * inv, cy * inv, cz * inv};
    graph::NodeId best = nodes.front();
    double bestM = std::numeric_limits<double>::infinity();
    for (graph::NodeId v : nodes) {  // nodes ascend, so strict < keeps the lowest on ties
      const double d = graph::euclideanM(g.position(v), centroid);
      if (d < bestM) bestM = d, best = v;
    }
    int32_t most = 0;
    for (const auto& [code, count] : votes) {  // ascending code: strict > keeps the smallest
      if (count > most) most = count, room.type = code;
    }
    room.summaryViewpoint = g.viewpointId(best);
    room.x = g.position(best).x, room.y = g.position(best).y, room.z = g.position(best).z;
    scene.rooms.push_back(std::move(room));
  }

  std::map<std::pair<int32_t, int32_t>, PairFlags> pairs;
  const auto flags = [&](graph::NodeId u, graph::NodeId v) -> PairFlags* {
    const int32_t a = roomOf[u], b = roomOf[v];
    if (a < 0 || b < 0 || a == b) return nullptr;
    return &pairs[{std::min(a, b), std::max(a, b)}];
  };
  const auto sees = [&](graph::NodeId u, graph::NodeId v) {
    return g.visible(u, v) || g.visible(v, u);
  };
  // An edge whose straight line runs past a viewpoint of a third room crosses that room (two
  // doorways in line): it shows access, not a doorway between its end rooms.
  const auto crossesThirdRoom = [&](graph::NodeId u, graph::NodeId v) {
    const graph::Vec3 &pu = g.position(u), &pv = g.position(v);
    const double dx = pv.x - pu.x, dy = pv.y - pu.y, len2 = dx * dx + dy * dy;
    if (len2 <= 0) return false;
    for (graph::NodeId k = 0; k < n; ++k) {
      if (roomOf[k] < 0 || roomOf[k] == roomOf[u] || roomOf[k] == roomOf[v]) continue;
      const graph::Vec3& pk = g.position(k);
      if (std::abs(pk.z - pu.z) >= kSameFloorDzM) continue;
      const double t = ((pk.x - pu.x) * dx + (pk.y - pu.y) * dy) / len2;
      if (t <= kThroughEndFraction || t >= 1.0 - kThroughEndFraction) continue;
      if (std::hypot(pk.x - (pu.x + t * dx), pk.y - (pu.y + t * dy)) < kThroughRadiusM) return true;
    }
    return false;
  };
  std::vector<int32_t> mark(static_cast<size_t>(n), -1);
  for (graph::NodeId u = 0; u < n; ++u) {
    if (roomOf[u] < 0) continue;
    for (graph::NodeId v = u + 1; v < n; ++v) {
      if (sees(u, v)) {
        if (PairFlags* f = flags(u, v)) f->visible = true;
      }
    }
    // Nodes within kNavigableMaxHops = 2 edges of u (BFS of depth two).
    std::vector<graph::NodeId> reach;
    mark[u] = u;
    for (graph::NodeId v : g.neighbours(u)) {
      if (v > u) {
        PairFlags* f = flags(u, v);
        if (f != nullptr && !f->connected && !crossesThirdRoom(u, v)) f->connected = true;
      }
      if (mark[v] != u) mark[v] = u, reach.push_back(v);
    }
    const size_t firstRing = reach.size();
    for (size_t k = 0; k < firstRing; ++k) {
      for (graph::NodeId w : g.neighbours(reach[k])) {
        if (mark[w] != u) mark[w] = u, reach.push_back(w);
      }
    }
    for (graph::NodeId v : reach) {
      if (!sees(u, v)) continue;
      if (PairFlags* f = flags(u, v)) f->navigable = true;
    }
  }

  for (const auto& [ab, f] : pairs) {
    KnowledgeRelation r;
    r.a = ab.first, r.b = ab.second;
    r.connected = f.connected, r.navigable = f.navigable, r.visible = f.visible;
    const KnowledgeRoom& ra = scene.rooms[r.a];
    const KnowledgeRoom& rb = scene.rooms[r.b];
    const graph::NodeId na = *g.find(ra.summaryViewpoint), nb = *g.find(rb.summaryViewpoint);
    const double d = g.distanceM(na, nb);
    r.geodesicM = std::isfinite(d) ? d : -1.0;
    r.bearingRad = wrapTwoPi(std::atan2(rb.x - ra.x, rb.y - ra.y));
    scene.relations.push_back(r);
  }
  return scene;
}

io::Json rulesJson() {
  return {
      {"room", "region instance (region_index >= 0) with >= 1 included viewpoint"},
      {"summaryViewpoint", "included viewpoint of the room nearest its viewpoints' centroid"},
      {"type", "region code (majority label of the room's viewpoints)"},
      {"connected",
       "a navigable (unobstructed, both included) edge joins the two rooms and passes no viewpoint "
       "of a third "
       "room on its floor closer than throughRadiusM (projection inside the middle of the edge)"},
      {"visible", "a 'visible' flag holds between some viewpoints of the two rooms"},
      {"navigable", "some u, v of the two rooms see each other and are <= maxHops edges apart"},
      {"geodesic", "graph distance between summary viewpoints, metres; -1 unreachable"},
      {"bearing", "heading a -> b summary viewpoints, from +y towards +x, [0, 2pi)"}};
}

}  // namespace

KnowledgeSet buildFromLabels(const std::filesystem::path& root,
                             const std::vector<std::string>& scans, int32_t threads) {
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const std::vector<std::string> list = scans.empty() ? io::loadScanList(paths.scanList()) : scans;
  const io::RoomLabels labels = io::loadRoomLabels(paths.roomLabels());
  KnowledgeSet set;
  set.source = "labels";
  set.parameters = {{"builder", "labels"},
                    {"navigableMaxHops", kNavigableMaxHops},
                    {"throughRadiusM", kThroughRadiusM},
                    {"throughEndFraction", kThroughEndFraction},
                    {"sameFloorDzM", kSameFloorDzM},
                    {"rules", rulesJson()}};
  set.scans.resize(list.size());
  parallelFor(
      static_cast<int64_t>(list.size()),
      [&](int64_t i) {
        const std::string& scan = list[static_cast<size_t>(i)];
        const auto found = labels.scans.find(scan);
        WINNAV_CHECK(found != labels.scans.end(), paths.roomLabels().string(),
                     ": no labels for scan '", scan, "'");
        const graph::NavGraph g =
            graph::NavGraph::build(io::loadConnectivity(paths.connectivity(scan)));
        set.scans[static_cast<size_t>(i)] = buildScene(g, scan, found->second);
      },
      threads);
  return set;
}

}  // namespace winnav::knowledge
