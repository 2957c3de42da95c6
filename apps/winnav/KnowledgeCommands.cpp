// `winnav knowledge ...`: Locality Knowledge from labels or images, adjacency heat maps,
// locality maps and the image builder's scores.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "Commands.h"
#include "ConfigFlags.h"
#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/core/Timer.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/knowledge/Adjacency.h"
#include "winnav/knowledge/ImageKnowledge.h"
#include "winnav/knowledge/LabelKnowledge.h"
#include "winnav/knowledge/LocalityMapTable.h"
#include "winnav/knowledge/RoomExtents.h"
#include "winnav/viz/AdjacencyDrawing.h"
#include "winnav/viz/LocalityMapDrawing.h"
#include "winnav/viz/PlanDrawing.h"

namespace winnav::cli {
namespace {

struct KnowledgeAdjacencyOptions {
  std::string data, out, compare;
};

struct KnowledgeMapOptions {
  std::string data, scan, viewpoint, out;
  double headingRad = 0;
  knowledge::LocalityMapConfig map;
};

struct KnowledgeScoreOptions {
  std::string data, model, split = "val_unseen";
  knowledge::ImageBuilderConfig images;
};

std::vector<std::string> splitScans(const std::string& root, const std::string& split) {
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  std::vector<std::string> scans;
  for (const auto& e : io::loadR2R(paths.episodes(io::Task::kR2R, split))) {
    if (std::find(scans.begin(), scans.end(), e.scan) == scans.end()) scans.push_back(e.scan);
  }
  return scans;
}

knowledge::KnowledgeSet imageKnowledge(const std::string& root, const std::string& modelFile, bool sweep,
                                       const std::vector<std::string>& scans,
                                       knowledge::ImageBuilderConfig config,
                                       const std::filesystem::path& sweepCsv = {}) {
  const std::filesystem::path model =
      modelFile.empty() ? std::filesystem::path(root) / "models" / "cnn.pt" : std::filesystem::path(modelFile);
  std::error_code ec;
  WINNAV_CHECK(std::filesystem::is_regular_file(model, ec), "--model: ", model.string(),
               " does not exist; train one with: winnav features train-cnn --data ", root, " --out ",
               model.string());
  const RoomClassifierFns classifier = loadRoomClassifier(model);
  if (sweep) {
    std::vector<knowledge::SweepPoint> points;
    config = knowledge::sweepThresholds(root, splitScans(root, "train"), config, {}, &points, logLine);
    const auto best = std::max_element(points.begin(), points.end(), [](const auto& a, const auto& b) {
      return a.objective < b.objective;
    });
    if (!sweepCsv.empty()) {
      std::ostringstream csv;
      csv << "minMatchesSameRoom,ratio,minSeparationM,matchMembers,closeM,memberEdges,roomRecall,"
             "onePerRoomPrecision,adjacencyPrecision,adjacencyRecall,adjacencyF1,objective\n";
      for (const auto& p : points) {
        const auto& c = p.config;
        csv << c.minMatchesSameRoom << ',' << c.ratio << ',' << c.minSeparationM << ',' << c.matchMembers << ','
            << c.closeM << ',' << c.memberEdges << ',' << p.score.roomRecall << ',' << p.score.onePerRoomPrecision
            << ',' << p.score.adjacencyPrecision << ',' << p.score.adjacencyRecall << ',' << p.score.adjacencyF1
            << ',' << p.objective << '\n';
      }
      writeFileAtomically(sweepCsv, csv.str());
      std::fprintf(stderr, "every threshold set -> %s\n", sweepCsv.string().c_str());
    }
    std::vector<const knowledge::SweepPoint*> ranked;
    for (const auto& p : points) ranked.push_back(&p);
    std::stable_sort(ranked.begin(), ranked.end(), [](auto* a, auto* b) { return a->objective > b->objective; });
    std::fprintf(stderr, "best threshold sets (train houses):\n  sameRoom ratio  sep  members closeM edges | "
                         "recall one/room adjF1 objective\n");
    for (size_t i = 0; i < std::min<size_t>(8, ranked.size()); ++i) {
      const auto& c = ranked[i]->config;
      const auto& sc = ranked[i]->score;
      std::fprintf(stderr, "  %8d %5.2f %4.1f %7s %6.1f %5s | %6.3f %8.3f %5.3f %9.3f\n", c.minMatchesSameRoom,
                   c.ratio, c.minSeparationM, c.matchMembers ? "on" : "off", c.closeM, c.memberEdges ? "on" : "off",
                   sc.roomRecall, sc.onePerRoomPrecision, sc.adjacencyF1, ranked[i]->objective);
    }
    std::fprintf(stderr,
                 "sweep over %zu threshold sets on the train houses: chose minMatchesSameRoom %d, ratio %.2f, "
                 "minSeparation %.1f m, matchMembers %s, closeM %.1f m, memberEdges %s (room recall %.1f %%, one "
                 "per room %.1f %%, adjacency F1 %.3f)\n",
                 points.size(), config.minMatchesSameRoom, config.ratio, config.minSeparationM,
                 config.matchMembers ? "on" : "off", config.closeM, config.memberEdges ? "on" : "off",
                 100 * best->score.roomRecall,
                 100 * best->score.onePerRoomPrecision, best->score.adjacencyF1);
  }
  return knowledge::buildFromImages(
      root, config, classifier.classify, scans, logLine, classifier.classifyBatch);
}

void printScore(const std::string& what, const knowledge::KnowledgeScore& s) {
  std::printf("%s: %lld rooms, %lld summary viewpoints\n", what.c_str(), static_cast<long long>(s.rooms),
              static_cast<long long>(s.summaries));
  std::printf("  rooms found (recall)          %6.1f %%   (target >= 80)\n", 100 * s.roomRecall);
  std::printf("  one summary per room          %6.1f %%   (target >= 80)\n", 100 * s.onePerRoomPrecision);
  std::printf("  room type of summaries        %6.1f %%\n", 100 * s.typeAccuracy);
  std::printf("  adjacency precision / recall  %6.1f / %.1f %%   F1 %.3f (target >= 0.7)\n",
              100 * s.adjacencyPrecision, 100 * s.adjacencyRecall, s.adjacencyF1);
}

}  // namespace

void knowledgeBuild(const KnowledgeBuildOptions& o) {
  const Timer timer;
  const std::filesystem::path out =
      o.out.empty() ? std::filesystem::path(o.data) / "knowledge" : std::filesystem::path(o.out);
  knowledge::KnowledgeSet set = o.from == "labels" ? knowledge::buildFromLabels(o.data)
                                                   : imageKnowledge(o.data, o.model, o.sweep, {}, o.images, out / "sweep.csv");
  knowledge::writeKnowledge(set, out);
  size_t rooms = 0, relations = 0;
  for (const auto& s : set.scans) rooms += s.rooms.size(), relations += s.relations.size();
  std::cout << "knowledge from " << o.from << ": " << set.scans.size() << " scans, " << rooms << " rooms, "
            << relations << " relations -> " << (out / "knowledge.json").string() << '\n';
  const auto adjacency = knowledge::adjacencyFromKnowledge(set, knowledge::trainScans(o.data));
  knowledge::writeAdjacency(adjacency, out / "adjacency.json");
  viz::drawAdjacencyHeatmap(adjacency, "Room adjacency (" + o.from + "), train scans of " + o.data,
                            out / "adjacency.png");
  std::cout << "adjacency over " << adjacency.numScans << " train scans -> " << (out / "adjacency.json").string()
            << ", " << (out / "adjacency.png").string() << '\n';
  const knowledge::LocalityMapConfig& cfg = o.maps;
  cfg.validate();
  const auto maps = knowledge::LocalityMapTable::build(o.data, cfg);
  maps.save(out / "locality_maps.bin");
  std::cout << "locality maps " << cfg.grid << "x" << cfg.grid << " at " << cfg.cellM << " m for " << maps.size()
            << " viewpoints x 12 headings -> " << (out / "locality_maps.bin").string() << " (" << timer.seconds()
            << " s in all)\n";
  std::cout << "known cells by ring from the agent (labelled graphs: " << enumName(cfg.labels) << "):";
  for (const double k : maps.knownByRing()) std::printf(" %.1f %%", 100 * k);
  std::cout << '\n';
}

namespace {

void knowledgeAdjacency(const KnowledgeAdjacencyOptions& o) {
  const auto a = knowledge::adjacencyFromKnowledge(knowledge::buildFromLabels(o.data), knowledge::trainScans(o.data));
  if (o.compare.empty()) {
    viz::drawAdjacencyHeatmap(a, "Room adjacency, train scans of " + o.data, o.out);
  } else {
    const auto b =
        knowledge::adjacencyFromKnowledge(knowledge::buildFromLabels(o.compare), knowledge::trainScans(o.compare));
    viz::drawAdjacencyComparison(a, o.data, b, o.compare, o.out);
  }
  std::cout << "wrote " << o.out << '\n';
}

void knowledgeMap(const KnowledgeMapOptions& o) {
  const knowledge::LocalityMapConfig& cfg = o.map;
  cfg.validate();
  const io::DatasetPaths paths = io::DatasetPaths::open(o.data);
  const io::ScanConnectivity conn = io::loadConnectivity(paths.connectivity(o.scan));
  int32_t index = -1;
  for (size_t i = 0; i < conn.viewpoints.size(); ++i) {
    if (conn.viewpoints[i].id == o.viewpoint) index = static_cast<int32_t>(i);
  }
  WINNAV_CHECK(index >= 0, "--viewpoint: '", o.viewpoint, "' is not a viewpoint of scan '", o.scan, "'");
  WINNAV_CHECK(std::isfinite(o.headingRad), "--heading must be a finite number");
  const auto& vp = conn.viewpoints[static_cast<size_t>(index)];
  const std::filesystem::path houseFile = paths.root() / "houses" / (o.scan + ".json");
  std::error_code ec;
  std::vector<int8_t> cells;
  std::filesystem::path planPng;
  if (std::filesystem::exists(houseFile, ec)) {
    const world::House house = world::readHouse(houseFile);
    const int32_t floor = static_cast<int32_t>(std::floor(vp.pose[11] / house.floorHeightM));
    cells = knowledge::localityMapFromPlan(house, floor, vp.pose[3], vp.pose[7], o.headingRad, cfg);
    viz::PlanOverlay overlay;
    for (const auto& v : conn.viewpoints) overlay.viewpoints.push_back({v.pose[3], v.pose[7], v.pose[11]});
    overlay.path = {index};
    planPng = std::filesystem::temp_directory_path() / ("winnav_plan_" + std::to_string(getpid()) + ".png");
    viz::drawPlan(house, overlay, planPng, 30);
  } else {
    const io::RoomLabels labels = io::loadRoomLabels(paths.roomLabels());
    const knowledge::ScanObjects objects =
        cfg.labels == knowledge::LabelRule::kExtent ? knowledge::loadScanObjects(paths, {o.scan}) : knowledge::ScanObjects{};
    cells = knowledge::LabelledScan(conn, labels, objects, cfg).map(vp.pose[3], vp.pose[7], vp.pose[11], o.headingRad);
  }
  viz::drawLocalityMap(cells, cfg, o.scan + " / " + o.viewpoint.substr(0, 8) + "  " + viz::headingCaption(o.headingRad),
                       o.out, planPng);
  if (!planPng.empty()) std::filesystem::remove(planPng, ec);
  std::cout << "wrote " << o.out << '\n';
}

void knowledgeScore(const KnowledgeScoreOptions& o) {
  const Timer timer;
  const auto scans = splitScans(o.data, o.split);
  const auto set = imageKnowledge(o.data, o.model, false, scans, o.images);
  printScore("image-based builder on " + o.split + " (" + std::to_string(scans.size()) + " houses, " +
                 std::to_string(static_cast<int>(timer.seconds())) + " s)",
             knowledge::scoreKnowledgeSet(set, o.data));
  // What limits the room scores: how far apart the verified match counts of candidate pairs in
  // one room and in different rooms are.
  auto evidence = knowledge::collectMatchEvidence(o.data, scans, o.images);
  auto quantiles = [](std::vector<int32_t>& v) {
    std::sort(v.begin(), v.end());
    auto at = [&](double q) { return v.empty() ? 0 : v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))]; };
    return std::to_string(at(0.1)) + " / " + std::to_string(at(0.5)) + " / " + std::to_string(at(0.9));
  };
  std::printf("  verified matches of candidate pairs (10th / 50th / 90th percentile, %s check):\n",
              enumName(o.images.geometricCheck));
  std::printf("    same room   %6zu pairs   %s\n", evidence.sameRoom.size(), quantiles(evidence.sameRoom).c_str());
  std::printf("    other rooms %6zu pairs   %s\n", evidence.otherRoom.size(), quantiles(evidence.otherRoom).c_str());
}

}  // namespace

void registerKnowledgeCommands(CLI::App& app) {
  auto* know = app.add_subcommand("knowledge", "Locality Knowledge: rooms, adjacency, locality maps");
  know->require_subcommand(1);
  auto kb = std::make_shared<KnowledgeBuildOptions>();
  auto* kbCmd = know->add_subcommand("build", "Build the Locality Knowledge of a dataset root");
  kbCmd->add_option("--data", kb->data, "dataset root")->required();
  kbCmd->add_option("--from", kb->from, "labels | images")->check(CLI::IsMember({"labels", "images"}));
  kbCmd->add_option("--model", kb->model, "room classifier for --from images (default ROOT/models/cnn.pt)");
  addConfigFlags(kbCmd, kb->images);
  kbCmd->add_flag("--sweep", kb->sweep, "choose the image builder's thresholds by a sweep on the train houses");
  addConfigFlags(kbCmd, kb->maps);
  kbCmd->add_option("--out", kb->out, "output folder (default ROOT/knowledge)");
  kbCmd->callback([kb] { knowledgeBuild(*kb); });
  auto ka = std::make_shared<KnowledgeAdjacencyOptions>();
  auto* kaCmd = know->add_subcommand("adjacency", "Room adjacency heat maps of the train scans (Fig. 2)");
  kaCmd->add_option("--data", ka->data, "dataset root")->required();
  kaCmd->add_option("--compare", ka->compare, "a second dataset root to draw side by side");
  kaCmd->add_option("--out", ka->out, "PNG file")->required();
  kaCmd->callback([ka] { knowledgeAdjacency(*ka); });
  auto km = std::make_shared<KnowledgeMapOptions>();
  auto* kmCmd = know->add_subcommand("map", "Draw the locality map of a viewpoint and heading");
  kmCmd->add_option("--data", km->data, "dataset root")->required();
  kmCmd->add_option("--scan", km->scan, "scan id")->required();
  kmCmd->add_option("--viewpoint", km->viewpoint, "viewpoint id")->required();
  kmCmd->add_option("--heading", km->headingRad, "heading, radians")->required();
  addConfigFlags(kmCmd, km->map);
  kmCmd->add_option("--out", km->out, "PNG file")->required();
  kmCmd->callback([km] { knowledgeMap(*km); });
  auto ks = std::make_shared<KnowledgeScoreOptions>();
  auto* ksCmd = know->add_subcommand("score", "Score the image-based builder against the generator's ground truth");
  ksCmd->add_option("--data", ks->data, "procedural dataset root")->required();
  ksCmd->add_option("--model", ks->model, "room classifier (default ROOT/models/cnn.pt)");
  ksCmd->add_option("--split", ks->split, "split whose houses are scored");
  addConfigFlags(ksCmd, ks->images);
  ksCmd->callback([ks] { knowledgeScore(*ks); });
}

}  // namespace winnav::cli
