// `winnav world ...` and `winnav bench world`: the procedural world from the command line.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>

#include "Commands.h"
#include "winnav/core/Error.h"
#include "winnav/core/Paths.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/world/Calibration.h"
#include "winnav/world/PlanDrawing.h"
#include "winnav/world/Renderer.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::cli {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct LoadedScan {
  world::House house;
  io::ScanConnectivity connectivity;
};

LoadedScan loadScan(const std::string& data, const std::string& scan) {
  const io::DatasetPaths paths = io::DatasetPaths::open(data);
  const auto houseFile = paths.root() / "houses" / (scan + ".json");
  std::error_code ec;
  WINNAV_CHECK(std::filesystem::is_regular_file(houseFile, ec), houseFile.string(),
               ": missing (is --data a procedural world and --scan one of its scans?)");
  return {world::readHouse(houseFile), io::loadConnectivity(paths.connectivity(scan))};
}

size_t viewpointIndex(const LoadedScan& s, const std::string& viewpoint) {
  for (size_t i = 0; i < s.connectivity.viewpoints.size(); ++i) {
    if (s.connectivity.viewpoints[i].id == viewpoint) return i;
  }
  fail("--viewpoint: '", viewpoint, "' is not a viewpoint of scan '", s.house.scan, "'");
}

double percent(double part, int64_t total) {
  return 100.0 * part / static_cast<double>(std::max<int64_t>(1, total));
}

void progressBar(const char* what, int32_t done, int32_t total) {
  if (!isatty(fileno(stderr))) {  // a log file gets a line per quarter, not a redrawn bar
    if (done == total || (4 * done / total) != (4 * (done - 1) / total)) {
      std::fprintf(stderr, "%s: %d/%d\n", what, done, total);
    }
    return;
  }
  const int width = 30;
  const int filled = total > 0 ? width * done / total : width;
  std::fprintf(stderr, "\r%s [%s%s] %d/%d", what, std::string(static_cast<size_t>(filled), '#').c_str(),
               std::string(static_cast<size_t>(width - filled), '.').c_str(), done, total);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace

void worldGenerate(const WorldGenerateOptions& o) {
  world::WorldConfig config = o.houses > 0 ? world::WorldConfig::forHouses(o.houses, o.seed)
                                           : world::WorldConfig{};
  config.seed = o.seed;
  config.render = o.render;
  const auto t0 = Clock::now();
  const auto summary = world::generateWorld(o.out, config, [](int32_t done, int32_t total) {
    progressBar("generating houses", done, total);
  });
  std::cout << "world written to " << o.out << " in " << secondsSince(t0) << " s: "
            << summary.numHouses << " houses (" << config.numTrain << " train, "
            << config.numValUnseen << " val_unseen, " << config.numTest << " test), "
            << summary.numRooms << " rooms, " << summary.numViewpoints << " viewpoints, "
            << summary.numEdges << " edges, " << summary.numObjects << " objects\n";
  for (const auto& [split, c] : summary.splits) {
    std::cout << "  " << split << ": " << c.r2rPaths << " R2R paths (" << 3 * c.r2rPaths
              << " instructions), " << c.reverieItems << " REVERIE items\n";
  }
}

void worldRender(const WorldRenderOptions& o) {
  const LoadedScan s = loadScan(o.data, o.scan);
  const auto& vp = s.connectivity.viewpoints[viewpointIndex(s, o.viewpoint)];
  world::RenderConfig rc;
  rc.widthPx = o.widthPx;
  rc.heightPx = o.heightPx;
  const world::Renderer renderer(s.house, rc);
  WINNAV_CHECK(o.view >= -1 && o.view < 36, "--view must be 0..35 (or left out for the panorama), got ", o.view);
  if (o.view >= 0) {
    world::ViewImage image;
    renderer.renderView(vp.pose[3], vp.pose[7], vp.pose[11], o.view, image);
    world::writeViewPng(image, o.out);
  } else {
    world::writePanoramaStrip(renderer.renderPanorama(vp.pose[3], vp.pose[7], vp.pose[11]), o.out);
  }
  std::cerr << "wrote " << o.out << '\n';
}

void worldPlan(const WorldPlanOptions& o) {
  const LoadedScan s = loadScan(o.data, o.scan);
  world::PlanOverlay overlay;
  const auto& vps = s.connectivity.viewpoints;
  for (const auto& vp : vps) overlay.viewpoints.push_back({vp.pose[3], vp.pose[7], vp.pose[11]});
  for (size_t i = 0; i < vps.size(); ++i) {
    for (size_t j = i + 1; j < vps.size(); ++j) {
      if (vps[i].unobstructed[j]) overlay.edges.emplace_back(static_cast<int32_t>(i), static_cast<int32_t>(j));
    }
  }
  if (o.pathId >= 0) {
    const io::DatasetPaths paths = io::DatasetPaths::open(o.data);
    bool found = false;
    for (const char* split : {"train", "val_seen", "val_unseen", "test"}) {
      std::error_code ec;
      const auto file = paths.root() / "R2R" / (std::string("R2R_") + split + ".json");
      if (!std::filesystem::exists(file, ec)) continue;
      for (const auto& ep : io::loadR2R(file)) {
        if (ep.pathId != o.pathId || ep.scan != o.scan) continue;
        for (const auto& id : ep.path) overlay.path.push_back(static_cast<int32_t>(viewpointIndex(s, id)));
        found = true;
        std::cout << "path " << o.pathId << " (" << split << "): " << ep.instructions.front() << '\n';
        break;
      }
      if (found) break;
    }
    WINNAV_CHECK(found, "--path-id: no R2R path ", o.pathId, " in scan '", o.scan, "'");
  }
  world::drawPlan(s.house, overlay, o.out);
  std::cerr << "wrote " << o.out << '\n';
}

void worldCalibrate(const WorldCalibrateOptions& o) {
  const auto stats = world::computeRoomStatistics(resolveDataRoot(o.data));
  world::writeRoomStatistics(stats, o.out);
  int64_t rooms = 0, pairs = 0;
  for (const auto& [k, n] : stats.roomCounts) rooms += n;
  for (const auto& [k, n] : stats.adjacencyCounts) pairs += n;
  std::cout << "calibration of " << stats.numHouses << " train scans: " << rooms << " rooms, "
            << pairs << " adjacent room pairs -> " << o.out << '\n';
}

void worldStats(const WorldStatsOptions& o) {
  const auto ours = world::computeRoomStatistics(o.data);
  const world::RoomStatistics ref =
      o.compare.empty() ? world::matterportCalibration() : world::computeRoomStatistics(o.compare);
  const std::string refName = o.compare.empty() ? "Matterport3D train (embedded calibration)"
                                                : "reference " + o.compare + " (train)";
  auto totals = [](const world::RoomStatistics& s, int64_t& rooms, int64_t& pairs) {
    rooms = pairs = 0;
    for (const auto& [k, n] : s.roomCounts) rooms += n;
    for (const auto& [k, n] : s.adjacencyCounts) pairs += n;
  };
  int64_t oursRooms, oursPairs, refRooms, refPairs;
  totals(ours, oursRooms, oursPairs);
  totals(ref, refRooms, refPairs);
  std::printf("world %s (train): %d houses, %.1f rooms per house\n", o.data.c_str(), ours.numHouses,
              static_cast<double>(oursRooms) / std::max(1, ours.numHouses));
  std::printf("%s: %d houses, %.1f rooms per house\n\n", refName.c_str(), ref.numHouses,
              static_cast<double>(refRooms) / std::max(1, ref.numHouses));
  std::printf("%-14s %10s %10s\n", "room type", "world %", "ref %");
  std::set<std::string> codes;
  for (const auto& [k, n] : ours.roomCounts) codes.insert(k);
  for (const auto& [k, n] : ref.roomCounts) codes.insert(k);
  std::vector<std::pair<double, std::string>> byRef;
  for (const auto& c : codes) {
    const auto it = ref.roomCounts.find(c);
    byRef.emplace_back(it == ref.roomCounts.end() ? 0.0 : static_cast<double>(it->second), c);
  }
  std::sort(byRef.rbegin(), byRef.rend());
  for (const auto& [n, c] : byRef) {
    const auto it = ours.roomCounts.find(c);
    const double mine = it == ours.roomCounts.end() ? 0.0 : static_cast<double>(it->second);
    std::printf("%-14s %10.1f %10.1f\n", world::roomTypeName(c).c_str(),
                percent(mine, oursRooms), percent(n, refRooms));
  }
  std::vector<std::pair<int64_t, std::pair<std::string, std::string>>> top;
  for (const auto& [k, n] : ref.adjacencyCounts) top.emplace_back(n, k);
  std::sort(top.rbegin(), top.rend());
  std::printf("\n%-30s %10s %10s\n", "top 15 adjacent pairs (ref)", "world %", "ref %");
  for (size_t i = 0; i < std::min<size_t>(15, top.size()); ++i) {
    const auto& [a, b] = top[i].second;
    const std::string name = world::roomTypeName(a) + " - " + world::roomTypeName(b);
    std::printf("%-30s %10.1f %10.1f\n", name.c_str(),
                percent(static_cast<double>(ours.adjacency(a, b)), oursPairs),
                percent(static_cast<double>(top[i].first), refPairs));
  }
  std::printf("\nJensen-Shannon divergence (base 2) of the adjacency distributions: %.3f\n",
              world::adjacencyJsDivergence(ours, ref));
}

void benchWorld(const BenchWorldOptions& o) {
  world::WorldConfig config;
  config.seed = o.seed;
  // Houses per second: generation + viewpoints + connectivity, one thread.
  const auto t0 = Clock::now();
  int64_t viewpoints = 0;
  std::vector<std::pair<world::House, world::Scene>> houses;
  for (int32_t i = 0; i < o.houses; ++i) {
    houses.push_back(world::generateValidHouse(config, i));
    viewpoints += static_cast<int64_t>(houses.back().second.viewpoints.size());
  }
  const double genS = secondsSince(t0);
  std::printf("houses: %d generated with viewpoints and connectivity in %.2f s: %.1f houses/s (1 thread)\n",
              o.houses, genS, o.houses / genS);
  // Views per second at 160x120 on 1 and 2 threads.
  std::vector<world::ViewImage> views;
  {  // warm-up: first-touch of buffers and textures is not rendering speed
    const world::Renderer renderer(houses.front().first, world::RenderConfig{});
    const auto& vp = houses.front().second.viewpoints.front();
    for (int k = 0; k < 3; ++k) renderer.renderPanorama(vp.x, vp.y, vp.z, views);
  }
  double perThread[3] = {0, 0, 0};
  for (const int32_t threads : {1, 2}) {
    world::RenderConfig rc;
    rc.threads = threads;
    int64_t rendered = 0;
    const auto t1 = Clock::now();
    for (const auto& [house, scene] : houses) {
      const world::Renderer renderer(house, rc);
      for (size_t v = 0; v < scene.viewpoints.size() && v < 8; ++v) {
        const auto& vp = scene.viewpoints[v];
        renderer.renderPanorama(vp.x, vp.y, vp.z, views);
        rendered += 36;
      }
    }
    perThread[threads] = static_cast<double>(rendered) / secondsSince(t1);
  }
  std::printf("renderer 160x120 RGB-D: %.0f views/s on 1 thread, %.0f views/s on 2 threads "
              "(%.0f per core, %.2fx)\n",
              perThread[1], perThread[2], perThread[2] / 2, perThread[2] / perThread[1]);
  const double perHouse = static_cast<double>(viewpoints) / o.houses;
  const double all = perHouse * 80 * 36;
  std::printf("default benchmark (80 houses, ~%.0f viewpoints each): %.0f views -> %.0f s to render on 2 threads\n",
              perHouse, all, all / perThread[2]);
}

}  // namespace winnav::cli
