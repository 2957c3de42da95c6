#pragma once
/// Writes a procedural world as a standard dataset root (SPEC section 3): connectivity, R2R and
/// REVERIE episodes, room labels, REVERIE BBox files and object positions, house geometry, and
/// rendered panoramas on request. Every command that reads Matterport3D data reads it.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>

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

/// Generates the world into `root` (created if missing). Refuses a non-empty folder that is
/// not an earlier winnav world (no `world.json`), so nothing of a user's is overwritten.
/// `progress(done, total)` is called after each house. Same config, same bytes.
WorldSummary generateWorld(const std::filesystem::path& root, const WorldConfig& config,
                           const std::function<void(int32_t, int32_t)>& progress = {});

}  // namespace winnav::world
