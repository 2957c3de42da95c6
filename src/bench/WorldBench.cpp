#include "winnav/bench/WorldBench.h"

#include <utility>
#include <vector>

#include "winnav/core/Timer.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::bench {

WorldBenchResult runWorldBench(int32_t houses, uint64_t seed) {
  WorldBenchResult r;
  r.houses = houses;
  world::WorldConfig config;
  config.seed = seed;
  // Houses per second: generation + viewpoints + connectivity, one thread.
  const Timer generation;
  std::vector<std::pair<world::House, world::Scene>> generated;
  for (int32_t i = 0; i < houses; ++i) {
    generated.push_back(world::generateValidHouse(config, i));
    r.viewpoints += static_cast<int64_t>(generated.back().second.viewpoints.size());
  }
  r.generateS = generation.seconds();
  // Views per second at 160x120 on 1 and 2 threads.
  std::vector<world::ViewImage> views;
  {  // warm-up: first-touch of buffers and textures is not rendering speed
    const world::Renderer renderer(generated.front().first, world::RenderConfig{});
    const auto& vp = generated.front().second.viewpoints.front();
    for (int k = 0; k < 3; ++k) renderer.renderPanorama(vp.x, vp.y, vp.z, views);
  }
  for (const int32_t threads : {1, 2}) {
    world::RenderConfig rc;
    rc.threads = threads;
    int64_t rendered = 0;
    const Timer rendering;
    for (const auto& [house, scene] : generated) {
      const world::Renderer renderer(house, rc);
      for (size_t v = 0; v < scene.viewpoints.size() && v < 8; ++v) {
        const auto& vp = scene.viewpoints[v];
        renderer.renderPanorama(vp.x, vp.y, vp.z, views);
        rendered += 36;
      }
    }
    (threads == 1 ? r.viewsPerS1 : r.viewsPerS2) = static_cast<double>(rendered) / rendering.seconds();
  }
  return r;
}

}  // namespace winnav::bench
