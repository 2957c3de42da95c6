#pragma once
/// Writes a procedural world as a standard dataset root (SPEC section 3): connectivity, R2R and
/// REVERIE episodes, room labels, REVERIE BBox files and object positions, house geometry, and
/// rendered panoramas on request. Every command that reads Matterport3D data reads it.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "winnav/graph/NavGraph.h"
#include "winnav/world/HouseGenerator.h"
#include "winnav/world/Renderer.h"
#include "winnav/world/SceneGraph.h"

namespace winnav::world {

struct WorldConfig {
  uint64_t seed = 0;
  int32_t numTrain = 60;       ///< houses of train and val_seen
  int32_t numValUnseen = 10;
  int32_t numTest = 10;
  int32_t r2rPathsPerHouse = 20;      ///< train, val_unseen and test houses
  int32_t valSeenPathsPerHouse = 4;   ///< extra paths in each train house for val_seen
  int32_t reveriePerHouse = 10;
  int32_t reverieValSeenPerHouse = 2;
  bool render = false;                ///< write renders/<scan>/<viewpoint>.png panoramas
  RenderConfig renderConfig;
  GeneratorConfig generator;
  SceneConfig scene;
  int32_t threads = 0;                ///< houses generated in parallel (0: default)

  /// The world's own fields (the nested configs list theirs). Path ids are
  /// house·1000 + {0, 400, 500, 900} + k, hence the episode ranges.
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("seed", "world seed").flag("--seed"), c.seed);
    visit(Field("numTrain", "houses of train and val_seen").atLeast(1), c.numTrain);
    visit(Field("numValUnseen", "val_unseen houses").atLeast(1), c.numValUnseen);
    visit(Field("numTest", "test houses").atLeast(1), c.numTest);
    visit(Field("r2rPathsPerHouse", "R2R paths per house").in(1, 400), c.r2rPathsPerHouse);
    visit(Field("valSeenPathsPerHouse", "extra val_seen paths per train house").in(1, 100), c.valSeenPathsPerHouse);
    visit(Field("reveriePerHouse", "REVERIE items per house").in(1, 400), c.reveriePerHouse);
    visit(Field("reverieValSeenPerHouse", "extra REVERIE val_seen items per train house").in(1, 100),
          c.reverieValSeenPerHouse);
    visit(Field("render", "also render every viewpoint's panorama to renders/").flag("--render"), c.render);
    visit(Field("threads", "houses generated in parallel (0: default)").atLeast(0), c.threads);
  }

  /// Splits `numHouses` like the default benchmark: 75 % train, the rest halved.
  static WorldConfig forHouses(int32_t numHouses, uint64_t seed);
  void validate() const;
};

/// Episode counts of one split.
struct SplitCounts {
  int64_t r2rPaths = 0;
  int64_t reverieItems = 0;
};

struct WorldSummary {
  int32_t numHouses = 0;
  int64_t numViewpoints = 0;
  int64_t numEdges = 0;
  int64_t numRooms = 0;
  int64_t numObjects = 0;
  int32_t redrawnHouses = 0;  ///< houses whose first draw failed a check
  std::map<std::string, SplitCounts> splits;
};

/// Split of house `index` ("train", "val_unseen" or "test").
std::string houseSplit(const WorldConfig& config, int32_t index);

/// A house of the world with its scene: draws again (attempt 1, 2, ...) until the scene is
/// connected and every room has a viewpoint. Throws Error after 50 failed draws.
std::pair<House, Scene> generateValidHouse(const WorldConfig& config, int32_t index,
                                           int32_t* attempts = nullptr);

/// Whether a shortest path has the shape of an R2R path: 4–7 viewpoints, its ends 5–20 m apart
/// along the graph.
bool isR2RPathShape(const graph::NavGraph& g, const std::vector<graph::NodeId>& path);

/// Generates the world into `root` (created if missing). A non-empty folder is refused, so that
/// nothing of a user's is overwritten and no earlier world's scans, features or knowledge are
/// left beside the new ones; with `replace`, a folder holding an earlier winnav world
/// (`world.json`) is cleared first. A non-empty folder without world.json is always refused.
/// `progress(done, total)` is called after each house. Same config, same bytes.
WorldSummary generateWorld(const std::filesystem::path& root, const WorldConfig& config,
                           const std::function<void(int32_t, int32_t)>& progress = {}, bool replace = false);

}  // namespace winnav::world
