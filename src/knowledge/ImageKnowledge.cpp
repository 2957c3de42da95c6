#include "winnav/knowledge/ImageKnowledge.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "winnav/core/Error.h"
#include "winnav/core/Parallel.h"
#include "winnav/core/Rng.h"
#include "winnav/graph/NavGraph.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/RoomLabels.h"

namespace winnav::knowledge {
namespace fs = std::filesystem;

namespace {

constexpr double kSameFloorM = 1.5;
constexpr int32_t kHorizonFirst = 12, kHorizonViews = 12;

bool sameFloor(const graph::Vec3& a, const graph::Vec3& b) { return std::abs(a.z - b.z) < kSameFloorM; }

double planarM(const graph::Vec3& a, const graph::Vec3& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// ORB keypoints of a panorama's horizon views, pooled: row k of `desc` is keypoint k.
struct PanoramaFeatures {
  cv::Mat desc;
  std::vector<cv::Point2f> points;
  std::vector<int8_t> view;  // horizon view 0..11 of each keypoint
};

PanoramaFeatures describe(const world::Renderer& renderer, const graph::Vec3& p,
                          const ImageBuilderConfig& config) {
  // Parameters of Renderer.h, which checks that its textures give ORB enough keypoints.
  cv::Ptr<cv::ORB> orb = cv::ORB::create(config.orbFeatures, 1.2f, 8, 15, 0, 2,
                                         cv::ORB::HARRIS_SCORE, 15, 10);
  PanoramaFeatures f;
  std::vector<cv::Mat> parts;
  world::ViewImage image;
  for (int32_t k = 0; k < kHorizonViews; ++k) {
    renderer.renderView(p.x, p.y, p.z, kHorizonFirst + k, image);
    const cv::Mat rgb(image.heightPx, image.widthPx, CV_8UC3, image.rgb.data());
    cv::Mat grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat desc;
    orb->detectAndCompute(grey, cv::noArray(), keypoints, desc);
    if (desc.empty()) continue;
    for (const cv::KeyPoint& kp : keypoints) {
      f.points.push_back(kp.pt);
      f.view.push_back(static_cast<int8_t>(k));
    }
    parts.push_back(desc);
  }
  if (!parts.empty()) cv::vconcat(parts, f.desc);
  return f;
}

// Largest inlier set of a homography between the two point lists (RANSAC on minimal samples
// solved by cv::getPerspectiveTransform; seeded so the result is reproducible).
int32_t homographyInliers(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b,
                          double thresholdPx, int32_t iterations, uint64_t seed) {
  const int32_t n = static_cast<int32_t>(a.size());
  if (n < 4) return 0;
  Rng rng(seed);
  const double thr2 = thresholdPx * thresholdPx;
  int32_t best = 0;
  std::array<cv::Point2f, 4> sa, sb;
  // Adaptive stop (99 % confidence of having drawn one all-inlier sample), capped by
  // `iterations`: most view pairs are settled after a few dozen hypotheses.
  int64_t needed = iterations;
  for (int64_t it = 0; it < std::min<int64_t>(iterations, needed) && best < n; ++it) {
    std::array<int32_t, 4> idx{};
    for (int32_t k = 0; k < 4; ++k) {
      bool fresh = false;
      while (!fresh) {
        idx[k] = static_cast<int32_t>(rng.uniformInt(0, n - 1));
        fresh = std::find(idx.begin(), idx.begin() + k, idx[k]) == idx.begin() + k;
      }
      sa[k] = a[idx[k]];
      sb[k] = b[idx[k]];
    }
    // Skip near-degenerate samples (three points almost on a line).
    bool degenerate = false;
    for (int32_t i = 0; i < 4 && !degenerate; ++i) {
      const cv::Point2f p = sa[(i + 1) % 4] - sa[i], q = sa[(i + 2) % 4] - sa[i];
      degenerate = std::abs(p.x * q.y - p.y * q.x) < 4.0f;
    }
    if (degenerate) continue;
    const cv::Mat h = cv::getPerspectiveTransform(sa.data(), sb.data());
    if (h.empty() || !cv::checkRange(h)) continue;
    const double* m = h.ptr<double>();
    int32_t inliers = 0;
    for (int32_t i = 0; i < n; ++i) {
      const double w = m[6] * a[i].x + m[7] * a[i].y + m[8];
      if (std::abs(w) < 1e-12) continue;
      const double x = (m[0] * a[i].x + m[1] * a[i].y + m[2]) / w;
      const double y = (m[3] * a[i].x + m[4] * a[i].y + m[5]) / w;
      const double dx = x - b[i].x, dy = y - b[i].y;
      inliers += dx * dx + dy * dy <= thr2;
    }
    if (inliers > best) {
      best = inliers;
      const double w = static_cast<double>(best) / n;
      const double miss = 1.0 - w * w * w * w;
      needed = miss <= 1e-12 ? 0 : static_cast<int64_t>(std::ceil(std::log(0.01) / std::log(miss)));
    }
  }
  return best;
}

// Verified matches of two panoramas for each ratio threshold.
std::vector<int32_t> matchPair(const PanoramaFeatures& fa, const PanoramaFeatures& fb,
                               const std::vector<double>& ratios, const ImageBuilderConfig& config,
                               uint64_t seed) {
  std::vector<int32_t> out(ratios.size(), 0);
  if (fa.desc.rows < 2 || fb.desc.rows < 2) return out;
  cv::BFMatcher matcher(cv::NORM_HAMMING, false);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(fa.desc, fb.desc, knn, 2);
  for (size_t r = 0; r < ratios.size(); ++r) {
    // Ratio-test survivors grouped by view pair.
    std::map<int32_t, std::pair<std::vector<cv::Point2f>, std::vector<cv::Point2f>>> groups;
    for (const std::vector<cv::DMatch>& m : knn) {
      if (m.size() < 2 || m[0].distance >= ratios[r] * m[1].distance) continue;
      const int32_t key = fa.view[m[0].queryIdx] * kHorizonViews + fb.view[m[0].trainIdx];
      auto& g = groups[key];
      g.first.push_back(fa.points[m[0].queryIdx]);
      g.second.push_back(fb.points[m[0].trainIdx]);
    }
    int32_t total = 0;
    for (const auto& [key, g] : groups) {
      if (static_cast<int32_t>(g.first.size()) < config.minInliers) continue;
      const int32_t inliers =
          homographyInliers(g.first, g.second, config.ransacThresholdPx, config.ransacIterations,
                            seed * 1000003ull + static_cast<uint64_t>(key));
      if (inliers >= config.minInliers) total += inliers;
    }
    out[r] = total;
  }
  return out;
}

}  // namespace

void ImageBuilderConfig::validate() const {
  WINNAV_CHECK(std::isfinite(sampleSpacingM) && sampleSpacingM >= 0,
               "ImageBuilderConfig: sampleSpacingM must be >= 0, got ", sampleSpacingM);
  WINNAV_CHECK(std::isfinite(minSeparationM) && minSeparationM >= 0,
               "ImageBuilderConfig: minSeparationM must be >= 0, got ", minSeparationM);
  WINNAV_CHECK(minMatchesSameRoom >= 1,
               "ImageBuilderConfig: minMatchesSameRoom must be >= 1, got ", minMatchesSameRoom);
  WINNAV_CHECK(ratio > 0 && ratio <= 1, "ImageBuilderConfig: ratio must be in (0, 1], got ", ratio);
  WINNAV_CHECK(minInliers >= 4, "ImageBuilderConfig: minInliers must be >= 4, got ", minInliers);
  WINNAV_CHECK(std::isfinite(ransacThresholdPx) && ransacThresholdPx > 0,
               "ImageBuilderConfig: ransacThresholdPx must be > 0, got ", ransacThresholdPx);
  WINNAV_CHECK(ransacIterations >= 1,
               "ImageBuilderConfig: ransacIterations must be >= 1, got ", ransacIterations);
  WINNAV_CHECK(std::isfinite(closeM) && closeM >= 0, "ImageBuilderConfig: closeM must be >= 0, got ",
               closeM);
  WINNAV_CHECK(maxMatchesOccluded >= 0,
               "ImageBuilderConfig: maxMatchesOccluded must be >= 0, got ", maxMatchesOccluded);
  WINNAV_CHECK(minMatchesNavigable >= 1,
               "ImageBuilderConfig: minMatchesNavigable must be >= 1, got ", minMatchesNavigable);
  WINNAV_CHECK(std::isfinite(maxPairM) && maxPairM > 0,
               "ImageBuilderConfig: maxPairM must be > 0, got ", maxPairM);
  WINNAV_CHECK(orbFeatures >= 10, "ImageBuilderConfig: orbFeatures must be >= 10, got ", orbFeatures);
  WINNAV_CHECK(renderWidthPx >= 32 && renderWidthPx <= 4096 && renderHeightPx >= 32 &&
                   renderHeightPx <= 4096,
               "ImageBuilderConfig: render size must be in 32..4096, got ", renderWidthPx, "x",
               renderHeightPx);
  WINNAV_CHECK(threads >= 1, "ImageBuilderConfig: threads must be >= 1, got ", threads);
}

io::Json ImageBuilderConfig::toJson() const {
  return io::Json{{"sampleSpacingM", sampleSpacingM},
                  {"minSeparationM", minSeparationM},
                  {"minMatchesSameRoom", minMatchesSameRoom},
                  {"ratio", ratio},
                  {"minInliers", minInliers},
                  {"ransacThresholdPx", ransacThresholdPx},
                  {"ransacIterations", ransacIterations},
                  {"closeM", closeM},
                  {"maxMatchesOccluded", maxMatchesOccluded},
                  {"minMatchesNavigable", minMatchesNavigable},
                  {"maxPairM", maxPairM},
                  {"memberEdges", memberEdges},
                  {"matchMembers", matchMembers},
                  {"orbFeatures", orbFeatures},
                  {"renderWidthPx", renderWidthPx},
                  {"renderHeightPx", renderHeightPx}};
}

std::vector<int32_t> sampleCandidates(const io::ScanConnectivity& graph, double sampleSpacingM,
                                      double minSeparationM) {
  const double spacing = std::max(sampleSpacingM, minSeparationM);
  std::vector<graph::Vec3> kept;
  std::vector<int32_t> out;
  int32_t node = 0;
  for (const io::ViewpointRecord& r : graph.viewpoints) {
    if (!r.included) continue;
    const auto p = r.position();
    const graph::Vec3 v{p[0], p[1], p[2]};
    bool far = true;
    for (const graph::Vec3& k : kept) {
      if (sameFloor(k, v) && planarM(k, v) < spacing) {
        far = false;
        break;
      }
    }
    if (far) {
      kept.push_back(v);
      out.push_back(node);
    }
    ++node;
  }
  return out;
}

MatchTable matchCandidates(const world::House& house, const io::ScanConnectivity& graph,
                           const std::vector<int32_t>& candidates,
                           const std::vector<double>& ratios, const ImageBuilderConfig& config) {
  config.validate();
  WINNAV_CHECK(!ratios.empty(), "matchCandidates: no ratio thresholds");
  std::vector<graph::Vec3> positions;
  for (const io::ViewpointRecord& r : graph.viewpoints) {
    if (!r.included) continue;
    const auto p = r.position();
    positions.push_back({p[0], p[1], p[2]});
  }
  for (int32_t c : candidates) {
    WINNAV_CHECK(c >= 0 && c < static_cast<int32_t>(positions.size()), graph.scan,
                 ": candidate ", c, " is not an included viewpoint");
  }
  const int32_t n = static_cast<int32_t>(candidates.size());
  world::RenderConfig rc;
  rc.widthPx = config.renderWidthPx;
  rc.heightPx = config.renderHeightPx;
  rc.threads = 1;
  const world::Renderer renderer(house, rc);
  std::vector<PanoramaFeatures> features(n);
  parallelFor(n, [&](int64_t i) { features[i] = describe(renderer, positions[candidates[i]], config); },
              config.threads);

  std::vector<std::pair<int32_t, int32_t>> pairs;
  for (int32_t i = 0; i < n; ++i) {
    for (int32_t j = i + 1; j < n; ++j) {
      const graph::Vec3& a = positions[candidates[i]];
      const graph::Vec3& b = positions[candidates[j]];
      if (sameFloor(a, b) && planarM(a, b) <= config.maxPairM) pairs.emplace_back(i, j);
    }
  }
  std::vector<std::vector<int32_t>> results(pairs.size());
  parallelFor(static_cast<int64_t>(pairs.size()),
              [&](int64_t p) {
                const auto [i, j] = pairs[p];
                results[p] = matchPair(features[i], features[j], ratios, config,
                                       static_cast<uint64_t>(candidates[i]) * 65536u +
                                           static_cast<uint64_t>(candidates[j]));
              },
              config.threads);
  MatchTable table;
  table.ratios = ratios;
  table.candidates = candidates;
  table.counts.assign(ratios.size(), std::vector<int32_t>(static_cast<size_t>(n) * n, -1));
  for (size_t p = 0; p < pairs.size(); ++p) {
    const auto [i, j] = pairs[p];
    for (size_t r = 0; r < ratios.size(); ++r) {
      table.counts[r][static_cast<size_t>(i) * n + j] = results[p][r];
      table.counts[r][static_cast<size_t>(j) * n + i] = results[p][r];
    }
  }
  return table;
}

SceneKnowledge assembleKnowledge(
    const io::ScanConnectivity& graph, const MatchTable& table, const ImageBuilderConfig& config,
    const std::function<std::pair<std::string, double>(int32_t viewpoint)>& roomTypes) {
  config.validate();
  const graph::NavGraph nav = graph::NavGraph::build(graph);
  const int32_t numNodes = nav.numNodes();
  WINNAV_CHECK(numNodes > 0, graph.scan, ": no included viewpoints");
  size_t ratioIndex = table.ratios.size();
  for (size_t r = 0; r < table.ratios.size(); ++r) {
    if (std::abs(table.ratios[r] - config.ratio) < 1e-9) ratioIndex = r;
  }
  WINNAV_CHECK(ratioIndex < table.ratios.size(), graph.scan, ": match table lacks ratio ",
               config.ratio);
  const std::vector<int32_t>& counts = table.counts[ratioIndex];
  const int32_t tableSize = static_cast<int32_t>(table.candidates.size());
  std::vector<int32_t> slotOf(numNodes, -1);
  for (int32_t s = 0; s < tableSize; ++s) slotOf[table.candidates[s]] = s;

  const std::vector<int32_t> candidates =
      sampleCandidates(graph, config.sampleSpacingM, config.minSeparationM);
  for (int32_t c : candidates) {
    WINNAV_CHECK(slotOf[c] >= 0, graph.scan, ": match table lacks candidate viewpoint ",
                 nav.viewpointId(c));
  }
  const int32_t n = static_cast<int32_t>(candidates.size());
  auto matches = [&](int32_t ci, int32_t cj) {
    return std::max(0, counts[static_cast<size_t>(slotOf[candidates[ci]]) * tableSize +
                              slotOf[candidates[cj]]]);
  };
  // The most central panorama of a room first: the one matching most of its neighbours.
  std::vector<int64_t> centrality(n, 0);
  for (int32_t i = 0; i < n; ++i) {
    for (int32_t j = 0; j < n; ++j) {
      if (i != j) centrality[i] += matches(i, j);
    }
  }
  std::vector<int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int32_t a, int32_t b) { return centrality[a] > centrality[b]; });
  std::vector<int32_t> keptCandidates;  // candidate indices of summaries, in keep order
  std::vector<int32_t> roomOfCandidate(n, -1);
  std::vector<int32_t> processed;  // candidates already given a room, in processing order
  for (int32_t c : order) {
    int32_t best = -1, bestMatches = 0;
    for (size_t k = 0; k < keptCandidates.size(); ++k) {
      const int32_t m = matches(c, keptCandidates[k]);
      if (m >= config.minMatchesSameRoom && m > bestMatches) {
        best = static_cast<int32_t>(k);
        bestMatches = m;
      }
    }
    if (config.matchMembers) {
      for (int32_t q : processed) {
        const int32_t m = matches(c, q);
        if (m >= config.minMatchesSameRoom && m > bestMatches) {
          best = roomOfCandidate[q];
          bestMatches = m;
        }
      }
    }
    processed.push_back(c);
    if (best < 0) {
      roomOfCandidate[c] = static_cast<int32_t>(keptCandidates.size());
      keptCandidates.push_back(c);
    } else {
      roomOfCandidate[c] = best;
    }
  }
  // Rooms in file order of their summary viewpoints, so ids do not depend on centrality ties.
  std::vector<int32_t> byNode(keptCandidates.size());
  std::iota(byNode.begin(), byNode.end(), 0);
  std::sort(byNode.begin(), byNode.end(), [&](int32_t a, int32_t b) {
    return candidates[keptCandidates[a]] < candidates[keptCandidates[b]];
  });
  std::vector<int32_t> roomId(keptCandidates.size());
  for (size_t r = 0; r < byNode.size(); ++r) roomId[byNode[r]] = static_cast<int32_t>(r);

  // Every viewpoint belongs to the room of its nearest candidate (geodesic, same floor).
  std::vector<int32_t> roomOfNode(numNodes, -1);
  std::vector<int32_t> candidateOfNode(numNodes, -1);
  for (int32_t v = 0; v < numNodes; ++v) {
    double best = std::numeric_limits<double>::infinity();
    for (int32_t c = 0; c < n; ++c) {
      const double d = nav.distanceM(v, candidates[c]);
      if (d < best && sameFloor(nav.position(v), nav.position(candidates[c]))) {
        best = d;
        candidateOfNode[v] = c;
      }
    }
    if (candidateOfNode[v] >= 0) roomOfNode[v] = roomId[roomOfCandidate[candidateOfNode[v]]];
  }

  SceneKnowledge out;
  out.scan = graph.scan;
  const int32_t numRooms = static_cast<int32_t>(keptCandidates.size());
  std::vector<int32_t> summaryCandidate(numRooms);
  for (int32_t r = 0; r < numRooms; ++r) summaryCandidate[r] = keptCandidates[byNode[r]];
  for (int32_t r = 0; r < numRooms; ++r) {
    const int32_t node = candidates[summaryCandidate[r]];
    KnowledgeRoom room;
    room.id = r;
    room.summaryViewpoint = nav.viewpointId(node);
    const graph::Vec3& p = nav.position(node);
    room.x = p.x, room.y = p.y, room.z = p.z;
    room.type = roomTypes ? roomTypes(node).first : std::string("-");
    out.rooms.push_back(room);
  }
  // Graph edges joining members of two rooms (and the best ORB evidence across them).
  std::map<std::pair<int32_t, int32_t>, int32_t> memberLinks;
  if (config.memberEdges) {
    for (int32_t v = 0; v < numNodes; ++v) {
      for (graph::NodeId w : nav.neighbours(v)) {
        const int32_t ra = roomOfNode[v], rb = roomOfNode[w];
        if (w <= v || ra < 0 || rb < 0 || ra == rb) continue;
        const int32_t m = candidateOfNode[v] == candidateOfNode[w]
                              ? 0
                              : matches(candidateOfNode[v], candidateOfNode[w]);
        auto key = std::minmax(ra, rb);
        auto it = memberLinks.find(key);
        if (it == memberLinks.end()) {
          memberLinks.emplace(key, m);
        } else {
          it->second = std::max(it->second, m);
        }
      }
    }
  }
  for (int32_t a = 0; a < numRooms; ++a) {
    for (int32_t b = a + 1; b < numRooms; ++b) {
      const int32_t na = candidates[summaryCandidate[a]], nb = candidates[summaryCandidate[b]];
      const double d = nav.distanceM(na, nb);
      if (!std::isfinite(d)) continue;
      const int32_t m = matches(summaryCandidate[a], summaryCandidate[b]);
      KnowledgeRelation rel;
      rel.a = a;
      rel.b = b;
      if (sameFloor(nav.position(na), nav.position(nb))) {
        if (d <= config.closeM) {
          rel.connected = true;
          rel.visible = m > config.maxMatchesOccluded;
        } else if (m >= config.minMatchesNavigable) {
          rel.navigable = true;
          rel.visible = true;
        }
      }
      const auto link = memberLinks.find({a, b});
      if (link != memberLinks.end()) {
        rel.connected = true;
        rel.visible = rel.visible || link->second > config.maxMatchesOccluded;
      }
      if (!rel.connected && !rel.navigable) continue;
      rel.geodesicM = d;
      const graph::Vec3& pa = nav.position(na);
      const graph::Vec3& pb = nav.position(nb);
      double bearing = std::atan2(pb.x - pa.x, pb.y - pa.y);
      if (bearing < 0) bearing += 2 * M_PI;
      rel.bearingRad = bearing;
      out.relations.push_back(rel);
    }
  }
  return out;
}

SceneKnowledge buildSceneFromImages(const world::House& house, const io::ScanConnectivity& graph,
                                    const ImageBuilderConfig& config,
                                    const PanoramaClassifier& classifier) {
  config.validate();
  const std::vector<int32_t> candidates =
      sampleCandidates(graph, config.sampleSpacingM, config.minSeparationM);
  WINNAV_CHECK(!candidates.empty(), graph.scan, ": no included viewpoints");
  const MatchTable table = matchCandidates(house, graph, candidates, {config.ratio}, config);
  world::RenderConfig rc;
  rc.widthPx = config.renderWidthPx;
  rc.heightPx = config.renderHeightPx;
  rc.threads = config.threads;
  const world::Renderer renderer(house, rc);
  const graph::NavGraph nav = graph::NavGraph::build(graph);
  return assembleKnowledge(graph, table, config, [&](int32_t node) {
    if (!classifier) return std::pair<std::string, double>("-", 0.0);
    const graph::Vec3& p = nav.position(node);
    return classifier(renderer.renderPanorama(p.x, p.y, p.z));
  });
}

KnowledgeSet buildFromImages(const fs::path& root, const ImageBuilderConfig& config,
                             const PanoramaClassifier& classifier,
                             const std::vector<std::string>& scans,
                             const KnowledgeProgressFn& progress,
                             const PanoramaBatchClassifier& batch) {
  config.validate();
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const std::vector<std::string> list = scans.empty() ? io::loadScanList(paths.scanList()) : scans;
  KnowledgeSet set;
  set.source = "images";
  set.parameters = config.toJson();
  for (size_t s = 0; s < list.size(); ++s) {
    const fs::path houseFile = root / "houses" / (list[s] + ".json");
    WINNAV_CHECK(fs::exists(houseFile), houseFile.string(),
                 ": missing (the image builder renders procedural houses)");
    const world::House house = world::readHouse(houseFile);
    const io::ScanConnectivity graph = io::loadConnectivity(paths.connectivity(list[s]));
    SceneKnowledge scene = buildSceneFromImages(house, graph, config, {});
    if (batch || classifier) {
      world::RenderConfig rc;
      rc.widthPx = config.renderWidthPx;
      rc.heightPx = config.renderHeightPx;
      rc.threads = config.threads;
      const world::Renderer renderer(house, rc);
      std::vector<std::vector<world::ViewImage>> panoramas;
      for (const KnowledgeRoom& r : scene.rooms) panoramas.push_back(renderer.renderPanorama(r.x, r.y, r.z));
      std::vector<std::pair<std::string, double>> types;
      if (batch) {
        types = batch(panoramas);
        WINNAV_CHECK(types.size() == panoramas.size(), list[s], ": the classifier returned ",
                     types.size(), " results for ", panoramas.size(), " panoramas");
      } else {
        for (const auto& p : panoramas) types.push_back(classifier(p));
      }
      for (size_t r = 0; r < scene.rooms.size(); ++r) scene.rooms[r].type = types[r].first;
    }
    set.scans.push_back(std::move(scene));
    if (progress) {
      progress("knowledge from images: " + list[s] + " (" + std::to_string(s + 1) + "/" +
               std::to_string(list.size()) + ")");
    }
  }
  return set;
}

namespace {
double ratioOf(int64_t num, int64_t den) {
  return den > 0 ? static_cast<double>(num) / static_cast<double>(den) : 0.0;
}
void finishScore(KnowledgeScore& s) {
  s.roomRecall = ratioOf(s.roomsFound, s.rooms);
  s.onePerRoomPrecision = ratioOf(s.summariesAlone, s.summaries);
  s.typeAccuracy = ratioOf(s.summariesTypeCorrect, s.summaries);
  s.adjacencyPrecision = ratioOf(s.correctPairs, s.predictedPairs);
  s.adjacencyRecall = ratioOf(s.correctPairs, s.truePairs);
  const double p = s.adjacencyPrecision, r = s.adjacencyRecall;
  s.adjacencyF1 = p + r > 0 ? 2 * p * r / (p + r) : 0.0;
}
}  // namespace

KnowledgeScore scoreKnowledge(const SceneKnowledge& built, const io::ScanConnectivity& graph,
                              const io::RoomLabels& labels) {
  const auto scanIt = labels.scans.find(graph.scan);
  WINNAV_CHECK(scanIt != labels.scans.end(), graph.scan, ": no room labels for this scan");
  const graph::NavGraph nav = graph::NavGraph::build(graph);
  auto regionOf = [&](const std::string& vp) {
    const io::RoomLabel* l = labels.find(graph.scan, vp);
    return l == nullptr ? -1 : l->regionIndex;
  };
  std::set<int32_t> trueRooms;
  std::set<std::pair<int32_t, int32_t>> truePairs;
  std::map<int32_t, std::string> roomType;
  for (int32_t v = 0; v < nav.numNodes(); ++v) {
    const int32_t rv = regionOf(nav.viewpointId(v));
    if (rv < 0) continue;
    trueRooms.insert(rv);
    roomType[rv] = labels.find(graph.scan, nav.viewpointId(v))->code;
    for (graph::NodeId w : nav.neighbours(v)) {
      const int32_t rw = regionOf(nav.viewpointId(w));
      if (rw >= 0 && rw != rv) truePairs.insert(std::minmax(rv, rw));
    }
  }
  KnowledgeScore s;
  s.rooms = static_cast<int64_t>(trueRooms.size());
  s.summaries = static_cast<int64_t>(built.rooms.size());
  s.truePairs = static_cast<int64_t>(truePairs.size());
  std::vector<int32_t> regionOfRoom(built.rooms.size(), -1);
  std::map<int32_t, int32_t> summariesIn;
  for (size_t r = 0; r < built.rooms.size(); ++r) {
    regionOfRoom[r] = regionOf(built.rooms[r].summaryViewpoint);
    if (regionOfRoom[r] >= 0) ++summariesIn[regionOfRoom[r]];
  }
  s.roomsFound = static_cast<int64_t>(summariesIn.size());
  for (size_t r = 0; r < built.rooms.size(); ++r) {
    const int32_t g = regionOfRoom[r];
    if (g < 0) continue;
    s.summariesAlone += summariesIn[g] == 1;
    s.summariesTypeCorrect += built.rooms[r].type == roomType[g];
  }
  std::set<std::pair<int32_t, int32_t>> predicted;
  for (const KnowledgeRelation& rel : built.relations) {
    if (!rel.connected) continue;
    WINNAV_CHECK(rel.a >= 0 && rel.b >= 0 && rel.a < static_cast<int32_t>(built.rooms.size()) &&
                     rel.b < static_cast<int32_t>(built.rooms.size()),
                 built.scan, ": relation (", rel.a, ", ", rel.b, ") names a missing room");
    const int32_t ga = regionOfRoom[rel.a], gb = regionOfRoom[rel.b];
    if (ga < 0 || gb < 0 || ga == gb) continue;
    predicted.insert(std::minmax(ga, gb));
  }
  s.predictedPairs = static_cast<int64_t>(predicted.size());
  for (const auto& p : predicted) s.correctPairs += truePairs.count(p);
  finishScore(s);
  return s;
}

void addScore(KnowledgeScore& total, const KnowledgeScore& part) {
  total.rooms += part.rooms;
  total.summaries += part.summaries;
  total.roomsFound += part.roomsFound;
  total.summariesAlone += part.summariesAlone;
  total.summariesTypeCorrect += part.summariesTypeCorrect;
  total.predictedPairs += part.predictedPairs;
  total.truePairs += part.truePairs;
  total.correctPairs += part.correctPairs;
  finishScore(total);
}

KnowledgeScore scoreKnowledgeSet(const KnowledgeSet& set, const fs::path& root) {
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const io::RoomLabels labels = io::loadRoomLabels(paths.roomLabels());
  KnowledgeScore total;
  for (const SceneKnowledge& scene : set.scans) {
    const fs::path file = paths.connectivity(scene.scan);
    if (!fs::exists(file)) continue;
    addScore(total, scoreKnowledge(scene, io::loadConnectivity(file), labels));
  }
  return total;
}

ImageBuilderConfig sweepThresholds(const fs::path& root, const std::vector<std::string>& trainScans,
                                   const ImageBuilderConfig& base, const SweepGrid& grid,
                                   std::vector<SweepPoint>* all,
                                   const KnowledgeProgressFn& progress) {
  base.validate();
  WINNAV_CHECK(!trainScans.empty(), "sweepThresholds: no scans");
  WINNAV_CHECK(!grid.minMatchesSameRoom.empty() && !grid.ratio.empty() &&
                   !grid.minSeparationM.empty() && !grid.matchMembers.empty(),
               "sweepThresholds: empty grid");
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const io::RoomLabels labels = io::loadRoomLabels(paths.roomLabels());
  std::vector<SweepPoint> points;
  for (double sep : grid.minSeparationM) {
    for (double ratio : grid.ratio) {
      for (int32_t minMatches : grid.minMatchesSameRoom) {
        for (bool members : grid.matchMembers) {
          SweepPoint p;
          p.config = base;
          p.config.minSeparationM = sep;
          p.config.ratio = ratio;
          p.config.minMatchesSameRoom = minMatches;
          p.config.matchMembers = members;
          p.config.validate();
          points.push_back(p);
        }
      }
    }
  }
  for (size_t s = 0; s < trainScans.size(); ++s) {
    const world::House house = world::readHouse(root / "houses" / (trainScans[s] + ".json"));
    const io::ScanConnectivity graph = io::loadConnectivity(paths.connectivity(trainScans[s]));
    // Every included viewpoint is described once; each separation picks its candidates from it.
    const std::vector<int32_t> everyone = sampleCandidates(graph, 0.0, 0.0);
    const MatchTable table = matchCandidates(house, graph, everyone, grid.ratio, base);
    for (SweepPoint& p : points) {
      addScore(p.score, scoreKnowledge(assembleKnowledge(graph, table, p.config, {}), graph, labels));
    }
    if (progress) {
      progress("threshold sweep: " + trainScans[s] + " (" + std::to_string(s + 1) + "/" +
               std::to_string(trainScans.size()) + ")");
    }
  }
  size_t best = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const KnowledgeScore& sc = points[i].score;
    const double r = sc.roomRecall, q = sc.onePerRoomPrecision;
    points[i].objective = (r + q > 0 ? 2 * r * q / (r + q) : 0.0) + 0.25 * sc.adjacencyF1;
    if (points[i].objective > points[best].objective) best = i;
  }
  const ImageBuilderConfig chosen = points[best].config;
  if (all != nullptr) *all = std::move(points);
  return chosen;
}

}  // namespace winnav::knowledge
