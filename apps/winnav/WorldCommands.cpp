// `winnav world ...` and `winnav bench world`: the procedural world from the command line.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>

#include "Commands.h"
#include "ConfigFlags.h"
#include "winnav/bench/WorldBench.h"
#include "winnav/core/Error.h"
#include "winnav/core/Paths.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/core/Timer.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/viz/PlanDrawing.h"
#include "winnav/world/Augment.h"
#include "winnav/world/Calibration.h"
#include "winnav/world/Renderer.h"
#include "winnav/world/WorldDataset.h"

namespace winnav::cli {
namespace {

struct WorldRenderOptions {
  std::string data, scan, viewpoint, out;
  int32_t view = -1;  ///< -1: the whole panorama (3 rows of 12 views)
  world::RenderConfig render;
};

struct WorldPlanOptions {
  std::string data, scan, out;
  int64_t pathId = -1;
};

struct WorldCalibrateOptions {
  std::string data, out;
};

struct WorldStatsOptions {
  std::string data, compare;
};

struct BenchWorldOptions {
  int32_t houses = 10;
  uint64_t seed = 0;
};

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

struct AugmentOptions {
  std::string data;
  std::filesystem::path out;
  world::AugmentConfig config;
};

void augment(const AugmentOptions& o) {
  const std::string root = resolveDataRoot(o.data);
  io::DatasetPaths::open(root).refuseInputAsOutput(o.out, "--out");
  const Timer timer;
  const world::AugmentReport r = world::writeAugmented(root, o.config, o.out, [](int32_t done, int32_t total) {
    countProgress("describing train scans", done, total);
  });
  std::printf("%s: %lld paths, %lld instructions (%.1f words each) over %zu train scans in %.1f s\n",
              o.out.string().c_str(), static_cast<long long>(r.paths), static_cast<long long>(r.instructions),
              r.instructions > 0 ? static_cast<double>(r.words) / static_cast<double>(r.instructions) : 0.0, r.scans.size(), timer.seconds());
  for (const auto& [scan, text] : r.examples) std::printf("  %s: %s\n", scan.c_str(), text.c_str());
}

}  // namespace

void worldGenerate(const WorldGenerateOptions& o) {
  world::WorldConfig config = o.world;
  if (o.houses > 0) {
    const world::WorldConfig split = world::WorldConfig::forHouses(o.houses, o.world.seed);
    config.numTrain = split.numTrain;
    config.numValUnseen = split.numValUnseen;
    config.numTest = split.numTest;
  }
  const Timer timer;
  const auto summary = world::generateWorld(
      o.out, config, [](int32_t done, int32_t total) { countProgress("generating houses", done, total); }, o.force);
  std::cout << "world written to " << o.out << " in " << timer.seconds() << " s: "
            << summary.numHouses << " houses (" << config.numTrain << " train, "
            << config.numValUnseen << " val_unseen, " << config.numTest << " test), "
            << summary.numRooms << " rooms, " << summary.numViewpoints << " viewpoints, "
            << summary.numEdges << " edges, " << summary.numObjects << " objects\n";
  for (const auto& [split, c] : summary.splits) {
    std::cout << "  " << split << ": " << c.r2rPaths << " R2R paths (" << 3 * c.r2rPaths
              << " instructions), " << c.reverieItems << " REVERIE items\n";
  }
}

namespace {

void worldRender(const WorldRenderOptions& o) {
  const LoadedScan s = loadScan(o.data, o.scan);
  const auto& vp = s.connectivity.viewpoints[viewpointIndex(s, o.viewpoint)];
  const world::Renderer renderer(s.house, o.render);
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
  viz::PlanOverlay overlay;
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
  viz::drawPlan(s.house, overlay, o.out);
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
    std::printf("%-14s %10.1f %10.1f\n", roomTypeName(c).c_str(),
                percent(mine, oursRooms), percent(n, refRooms));
  }
  std::vector<std::pair<int64_t, std::pair<std::string, std::string>>> top;
  for (const auto& [k, n] : ref.adjacencyCounts) top.emplace_back(n, k);
  std::sort(top.rbegin(), top.rend());
  std::printf("\n%-30s %10s %10s\n", "top 15 adjacent pairs (ref)", "world %", "ref %");
  for (size_t i = 0; i < std::min<size_t>(15, top.size()); ++i) {
    const auto& [a, b] = top[i].second;
    const std::string name = roomTypeName(a) + " - " + roomTypeName(b);
    std::printf("%-30s %10.1f %10.1f\n", name.c_str(),
                percent(static_cast<double>(ours.adjacency(a, b)), oursPairs),
                percent(static_cast<double>(top[i].first), refPairs));
  }
  std::printf("\nJensen-Shannon divergence (base 2) of the adjacency distributions: %.3f\n",
              world::adjacencyJsDivergence(ours, ref));
}

void benchWorld(const BenchWorldOptions& o) {
  const bench::WorldBenchResult r = bench::runWorldBench(o.houses, o.seed);
  std::printf("houses: %d generated with viewpoints and connectivity in %.2f s: %.1f houses/s (1 thread)\n",
              o.houses, r.generateS, o.houses / r.generateS);
  std::printf("renderer 160x120 RGB-D: %.0f views/s on 1 thread, %.0f views/s on 2 threads "
              "(%.0f per core, %.2fx)\n",
              r.viewsPerS1, r.viewsPerS2, r.viewsPerS2 / 2, r.viewsPerS2 / r.viewsPerS1);
  const double perHouse = static_cast<double>(r.viewpoints) / o.houses;
  const double all = perHouse * 80 * 36;
  std::printf("default benchmark (80 houses, ~%.0f viewpoints each): %.0f views -> %.0f s to render on 2 threads\n",
              perHouse, all, all / r.viewsPerS2);
}

}  // namespace

void registerWorldCommands(CLI::App& app) {
  auto* worldCmd = app.add_subcommand("world", "The procedural world: generate, render, draw, compare");
  worldCmd->require_subcommand(1);
  auto gen = std::make_shared<WorldGenerateOptions>();
  auto* genCmd = worldCmd->add_subcommand("generate", "Generate a procedural world as a dataset root");
  genCmd->add_option("--out", gen->out, "dataset root to write")->required();
  genCmd->add_option("--houses", gen->houses, "number of houses (default: 60 train / 10 val_unseen / 10 test)")
      ->check(CLI::Range(3, 999));
  genCmd->add_flag("--force", gen->force,
                   "clear an earlier winnav world in --out first (a folder without world.json is never cleared)");
  addConfigFlags(genCmd, gen->world);
  genCmd->callback([gen] { worldGenerate(*gen); });
  auto ren = std::make_shared<WorldRenderOptions>();
  auto* renCmd = worldCmd->add_subcommand("render", "Render a viewpoint's panorama or one view to PNG");
  renCmd->add_option("--data", ren->data, "procedural dataset root")->required();
  renCmd->add_option("--scan", ren->scan, "scan id")->required();
  renCmd->add_option("--viewpoint", ren->viewpoint, "viewpoint id")->required();
  renCmd->add_option("--out", ren->out, "PNG file")->required();
  renCmd->add_option("--view", ren->view, "view index 0..35 (default: all 36 as a panorama)");
  addConfigFlags(renCmd, ren->render);
  renCmd->callback([ren] { worldRender(*ren); });
  auto plan = std::make_shared<WorldPlanOptions>();
  auto* planCmd = worldCmd->add_subcommand("plan", "Draw the top-down plan of a house to PNG");
  planCmd->add_option("--data", plan->data, "procedural dataset root")->required();
  planCmd->add_option("--scan", plan->scan, "scan id")->required();
  planCmd->add_option("--out", plan->out, "PNG file")->required();
  planCmd->add_option("--path-id", plan->pathId, "draw this R2R path");
  planCmd->callback([plan] { worldPlan(*plan); });
  auto cal = std::make_shared<WorldCalibrateOptions>();
  auto* calCmd = worldCmd->add_subcommand(
      "calibrate", "Compute the room-type statistics of Matterport3D train scans (the generator's asset)");
  calCmd->add_option("--data", cal->data, "Matterport3D dataset root (default ../shared/data/mp3d)");
  calCmd->add_option("--out", cal->out, "JSON file to write")->required();
  calCmd->callback([cal] { worldCalibrate(*cal); });
  auto stats = std::make_shared<WorldStatsOptions>();
  auto* statsCmd = worldCmd->add_subcommand(
      "stats", "Room types and adjacency of a world's train houses next to Matterport3D");
  statsCmd->add_option("--data", stats->data, "dataset root")->required();
  statsCmd->add_option("--compare", stats->compare,
                       "reference dataset root (default: the embedded Matterport3D calibration)");
  statsCmd->callback([stats] { worldStats(*stats); });

  auto aug = std::make_shared<AugmentOptions>();
  auto* augCmd = app.add_subcommand(
      "augment", "Write augmented R2R paths or REVERIE items (--task) for the train scans of a dataset root");
  augCmd->add_option("--data", aug->data, "dataset root (default ../shared/data/mp3d)");
  augCmd->add_option("--out", aug->out, "JSON file to write (R2R or REVERIE format, as --task)")->required();
  addConfigFlags(augCmd, aug->config);
  augCmd->callback([aug] { augment(*aug); });
}

void registerWorldBench(CLI::App& bench) {
  auto o = std::make_shared<BenchWorldOptions>();
  auto* cmd = bench.add_subcommand("world", "Houses generated per second and views rendered per second");
  cmd->add_option("--houses", o->houses, "houses to generate")->check(CLI::Range(1, 200));
  cmd->add_option("--seed", o->seed, "world seed")->check(CLI::NonNegativeNumber);
  cmd->callback([o] { benchWorld(*o); });
}

}  // namespace winnav::cli
