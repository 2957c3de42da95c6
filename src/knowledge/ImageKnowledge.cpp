#include "winnav/knowledge/ImageKnowledge.h"

#include <algorithm>
#include <cmath>
#include <cstring>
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
#include "winnav/core/ViewGrid.h"
#include "winnav/graph/NavGraph.h"
#include "winnav/io/ConfigJson.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/world/Camera.h"

namespace winnav::knowledge {
namespace fs = std::filesystem;

namespace {

constexpr double kSameFloorM = 1.5;

bool sameFloor(const graph::Vec3& a, const graph::Vec3& b) { return std::abs(a.z - b.z) < kSameFloorM; }

double planarM(const graph::Vec3& a, const graph::Vec3& b) { return std::hypot(a.x - b.x, a.y - b.y); }

constexpr int32_t kBucketPx = 8;  // side of the keypoint lookup cells of the guided matcher

// ORB keypoints of a panorama's horizon views, pooled: row k of `desc` is keypoint k.
struct PanoramaFeatures {
  cv::Mat desc;
  std::vector<cv::Point2f> points;
  std::vector<int8_t> view;  // horizon view 0..11 of each keypoint
  // Depth-guided matching only: the camera position, each keypoint's world point (NaN where
  // the pixel saw nothing), the views' depth images and keypoints bucketed per view and cell.
  graph::Vec3 camera{};
  std::vector<std::array<float, 3>> world;
  std::vector<std::vector<float>> depth;           // [view][v * W + u]
  std::vector<std::vector<std::vector<int32_t>>> buckets;  // [view][cell] -> keypoints
  int32_t widthPx = 0, heightPx = 0;
};

int32_t bucketColumns(int32_t widthPx) { return (widthPx + kBucketPx - 1) / kBucketPx; }
int32_t bucketRows(int32_t heightPx) { return (heightPx + kBucketPx - 1) / kBucketPx; }

PanoramaFeatures describe(const world::Renderer& renderer, const graph::Vec3& p,
                          const ImageBuilderConfig& config) {
  // Parameters of Renderer.h, which checks that its textures give ORB enough keypoints.
  cv::Ptr<cv::ORB> orb = cv::ORB::create(config.orbFeatures, 1.2f, 8, 15, 0, 2,
                                         cv::ORB::HARRIS_SCORE, 15, 10);
  const bool guided = config.geometricCheck == GeometricCheck::kDepth;
  PanoramaFeatures f;
  f.camera = p;
  f.widthPx = config.renderWidthPx;
  f.heightPx = config.renderHeightPx;
  world::ViewCamera camera;
  camera.widthPx = f.widthPx;
  camera.heightPx = f.heightPx;
  const int32_t columns = bucketColumns(f.widthPx);
  if (guided) {
    f.depth.resize(kHeadingCount);
    f.buckets.assign(kHeadingCount, std::vector<std::vector<int32_t>>(
                                        static_cast<size_t>(columns) * bucketRows(f.heightPx)));
  }
  std::vector<cv::Mat> parts;
  world::ViewImage image;
  for (int32_t k = 0; k < kHeadingCount; ++k) {
    renderer.renderView(p.x, p.y, p.z, kHorizonFirstView + k, image);
    const cv::Mat rgb(image.heightPx, image.widthPx, CV_8UC3, image.rgb.data());
    cv::Mat grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat desc;
    orb->detectAndCompute(grey, cv::noArray(), keypoints, desc);
    if (guided) f.depth[k] = image.depthM;
    if (desc.empty()) continue;
    for (const cv::KeyPoint& kp : keypoints) {
      const int32_t index = static_cast<int32_t>(f.points.size());
      f.points.push_back(kp.pt);
      f.view.push_back(static_cast<int8_t>(k));
      if (!guided) continue;
      // OpenCV puts pixel centres at integers, the camera model at +0.5.
      const int32_t u = std::clamp(static_cast<int32_t>(kp.pt.x + 0.5f), 0, f.widthPx - 1);
      const int32_t v = std::clamp(static_cast<int32_t>(kp.pt.y + 0.5f), 0, f.heightPx - 1);
      f.buckets[k][static_cast<size_t>(v / kBucketPx) * columns + u / kBucketPx].push_back(index);
      const float d = image.depthM[static_cast<size_t>(v) * f.widthPx + u];
      const double heading = k * kViewIncrementRad;
      std::array<float, 3> w{NAN, NAN, NAN};
      if (d > 0) {
        const std::array<double, 3> ray = camera.rayDirection(heading, 0.0, kp.pt.x + 0.5, kp.pt.y + 0.5);
        // depthM is along the optical axis (sin h, cos h, 0); scale the unit ray to it.
        const double along = d / (ray[0] * std::sin(heading) + ray[1] * std::cos(heading));
        w = {static_cast<float>(p.x + along * ray[0]), static_cast<float>(p.y + along * ray[1]),
             static_cast<float>(p.z + along * ray[2])};
      }
      f.world.push_back(w);
    }
    parts.push_back(desc);
  }
  if (!parts.empty()) cv::vconcat(parts, f.desc);
  return f;
}

int32_t hamming(const uint8_t* a, const uint8_t* b, int32_t bytes) {
  int32_t d = 0;
  for (int32_t i = 0; i + 8 <= bytes; i += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    d += __builtin_popcountll(x ^ y);
  }
  return d;
}

// Depth-guided matches of A's keypoints in B, one count per ratio: each keypoint of A with a
// world point is projected into the horizon view of B facing it; it is skipped when B's depth
// there says the point is hidden (or is not there), else its best and second-best Hamming
// distances among B's keypoints within guideRadiusPx of the projection decide (best within
// maxHammingDistance and, with a second one, below ratio × second).
std::vector<int32_t> guidedMatches(const PanoramaFeatures& a, const PanoramaFeatures& b,
                                   const std::vector<double>& ratios, const ImageBuilderConfig& config) {
  std::vector<int32_t> out(ratios.size(), 0);
  if (a.desc.empty() || b.desc.empty()) return out;
  world::ViewCamera camera;
  camera.widthPx = b.widthPx;
  camera.heightPx = b.heightPx;
  const int32_t columns = bucketColumns(b.widthPx), rows = bucketRows(b.heightPx);
  const double radius = config.guideRadiusPx, radius2 = radius * radius;
  const int32_t bytes = a.desc.cols;
  for (int32_t i = 0; i < static_cast<int32_t>(a.world.size()); ++i) {
    const std::array<float, 3>& w = a.world[i];
    if (std::isnan(w[0])) continue;
    const std::array<double, 3> offset{w[0] - b.camera.x, w[1] - b.camera.y, w[2] - b.camera.z};
    const int32_t k = headingStep(std::atan2(offset[0], offset[1]));
    double u = 0, v = 0, d = 0;
    if (!camera.project(k * kViewIncrementRad, 0.0, offset, u, v, d)) continue;
    if (u < 0 || v < 0 || u >= b.widthPx || v >= b.heightPx) continue;
    const float seen = b.depth[k][static_cast<size_t>(v) * b.widthPx + static_cast<size_t>(u)];
    if (!(seen > 0) || std::abs(seen - d) > config.depthTolerance * d + 0.05) continue;
    const double x = u - 0.5, y = v - 0.5;
    int32_t best = std::numeric_limits<int32_t>::max(), second = best;
    const int32_t c0 = std::max(0, static_cast<int32_t>((x - radius) / kBucketPx));
    const int32_t c1 = std::min(columns - 1, static_cast<int32_t>((x + radius) / kBucketPx));
    const int32_t r0 = std::max(0, static_cast<int32_t>((y - radius) / kBucketPx));
    const int32_t r1 = std::min(rows - 1, static_cast<int32_t>((y + radius) / kBucketPx));
    for (int32_t r = r0; r <= r1; ++r) {
      for (int32_t c = c0; c <= c1; ++c) {
        for (int32_t j : b.buckets[k][static_cast<size_t>(r) * columns + c]) {
          const double dx = b.points[j].x - x, dy = b.points[j].y - y;
          if (dx * dx + dy * dy > radius2) continue;
          const int32_t h = hamming(a.desc.ptr<uint8_t>(i), b.desc.ptr<uint8_t>(j), bytes);
          if (h < best) {
            second = best;
            best = h;
          } else if (h < second) {
            second = h;
          }
        }
      }
    }
    if (best > config.maxHammingDistance) continue;
    for (size_t q = 0; q < ratios.size(); ++q) {
      out[q] += second == std::numeric_limits<int32_t>::max() || best < ratios[q] * second;
    }
  }
  return out;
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
  if (config.geometricCheck == GeometricCheck::kDepth) {
    // Both directions must agree: the count is the smaller of A in B and B in A.
    std::vector<int32_t> ab = guidedMatches(fa, fb, ratios, config);
    const std::vector<int32_t> ba = guidedMatches(fb, fa, ratios, config);
    for (size_t r = 0; r < ab.size(); ++r) ab[r] = std::min(ab[r], ba[r]);
    return ab;
  }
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
      const int32_t key = fa.view[m[0].queryIdx] * kHeadingCount + fb.view[m[0].trainIdx];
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
  validateFields(*this, "ImageBuilderConfig");
  WINNAV_CHECK(threads >= 1, "ImageBuilderConfig: threads must be >= 1, got ", threads);
}

io::Json ImageBuilderConfig::toJson() const { return io::configToJson(*this); }

std::vector<int32_t> sampleCandidates(const io::ScanConnectivity& graph, double sampleSpacingM,
                                      double minSeparationM) {
  const double spacing = std::max(sampleSpacingM, minSeparationM);
  const graph::NavGraph nav = graph::NavGraph::build(graph);
  std::vector<int32_t> out;
  for (int32_t v = 0; v < nav.numNodes(); ++v) {
    bool far = true;
    for (int32_t k : out) {
      // Geodesic: a small room behind a wall keeps its own candidate.
      if (sameFloor(nav.position(k), nav.position(v)) && nav.distanceM(k, v) < spacing) {
        far = false;
        break;
      }
    }
    if (far) out.push_back(v);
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
  // Second pass: a dropped candidate joins the summary it matches best, now that every summary
  // is known (the first pass only saw those kept before it).
  for (int32_t c = 0; c < n; ++c) {
    int32_t best = roomOfCandidate[c];
    if (keptCandidates[best] == c) continue;
    int32_t bestMatches = matches(c, keptCandidates[best]);
    for (size_t k = 0; k < keptCandidates.size(); ++k) {
      const int32_t m = matches(c, keptCandidates[k]);
      if (m > bestMatches) {
        best = static_cast<int32_t>(k);
        bestMatches = m;
      }
    }
    roomOfCandidate[c] = best;
  }
  // Rooms in file order of their summary viewpoints, so ids do not depend on centrality ties.
  std::vector<int32_t> byNode(keptCandidates.size());
  std::iota(byNode.begin(), byNode.end(), 0);
  std::sort(byNode.begin(), byNode.end(), [&](int32_t a, int32_t b) {
    return candidates[keptCandidates[a]] < candidates[keptCandidates[b]];
  });
  std::vector<int32_t> roomId(keptCandidates.size());
  for (size_t r = 0; r < byNode.size(); ++r) roomId[byNode[r]] = static_cast<int32_t>(r);

  // Every other viewpoint belongs to the room of the candidate it shares most verified matches
  // with when the table has it (a door viewpoint goes to the room it looks into, not to the
  // nearest candidate, which may be across the door), else of its nearest candidate
  // (geodesic, same floor).
  std::vector<int32_t> roomOfNode(numNodes, -1);
  std::vector<int32_t> candidateOfNode(numNodes, -1);
  std::vector<int32_t> candidateIndex(numNodes, -1);
  for (int32_t c = 0; c < n; ++c) candidateIndex[candidates[c]] = c;
  for (int32_t v = 0; v < numNodes; ++v) {
    if (candidateIndex[v] >= 0) {
      candidateOfNode[v] = candidateIndex[v];
    } else {
      double best = std::numeric_limits<double>::infinity();
      int32_t bestMatches = 0;
      for (int32_t c = 0; c < n; ++c) {
        if (!sameFloor(nav.position(v), nav.position(candidates[c]))) continue;
        const int32_t m = slotOf[v] < 0 ? 0
                                        : std::max(0, counts[static_cast<size_t>(slotOf[v]) * tableSize +
                                                             slotOf[candidates[c]]]);
        const double d = nav.distanceM(v, candidates[c]);
        if (m > bestMatches || (m == bestMatches && d < best)) {
          best = d;
          bestMatches = m;
          candidateOfNode[v] = c;
        }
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
      if (bearing < 0) bearing += kTwoPi;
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
  // Every viewpoint is described: the candidates decide the rooms, the others join them.
  const std::vector<int32_t> everyone = sampleCandidates(graph, 0.0, 0.0);
  WINNAV_CHECK(!everyone.empty(), graph.scan, ": no included viewpoints");
  const MatchTable table = matchCandidates(house, graph, everyone, {config.ratio}, config);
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

MatchEvidence collectMatchEvidence(const fs::path& root, const std::vector<std::string>& scans,
                                   const ImageBuilderConfig& config) {
  config.validate();
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const io::RoomLabels labels = io::loadRoomLabels(paths.roomLabels());
  MatchEvidence out;
  for (const std::string& scan : scans) {
    const world::House house = world::readHouse(root / "houses" / (scan + ".json"));
    const io::ScanConnectivity graph = io::loadConnectivity(paths.connectivity(scan));
    const graph::NavGraph nav = graph::NavGraph::build(graph);
    const std::vector<int32_t> candidates =
        sampleCandidates(graph, config.sampleSpacingM, config.minSeparationM);
    const MatchTable table = matchCandidates(house, graph, candidates, {config.ratio}, config);
    std::vector<int32_t> region(candidates.size(), -1);
    for (size_t i = 0; i < candidates.size(); ++i) {
      const io::RoomLabel* l = labels.find(scan, nav.viewpointId(candidates[i]));
      if (l != nullptr) region[i] = l->regionIndex;
    }
    const size_t n = candidates.size();
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = i + 1; j < n; ++j) {
        const int32_t m = table.counts[0][i * n + j];
        if (m < 0 || region[i] < 0 || region[j] < 0) continue;
        (region[i] == region[j] ? out.sameRoom : out.otherRoom).push_back(m);
      }
    }
  }
  return out;
}

ImageBuilderConfig sweepThresholds(const fs::path& root, const std::vector<std::string>& trainScans,
                                   const ImageBuilderConfig& base, const SweepGrid& grid,
                                   std::vector<SweepPoint>* all,
                                   const KnowledgeProgressFn& progress) {
  base.validate();
  WINNAV_CHECK(!trainScans.empty(), "sweepThresholds: no scans");
  WINNAV_CHECK(!grid.minMatchesSameRoom.empty() && !grid.ratio.empty() &&
                   !grid.minSeparationM.empty() && !grid.matchMembers.empty() &&
                   !grid.closeM.empty() && !grid.memberEdges.empty(),
               "sweepThresholds: empty grid");
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  const io::RoomLabels labels = io::loadRoomLabels(paths.roomLabels());
  std::vector<SweepPoint> points;
  for (double sep : grid.minSeparationM) {
    for (double ratio : grid.ratio) {
      for (int32_t minMatches : grid.minMatchesSameRoom) {
        for (bool members : grid.matchMembers) {
          for (double close : grid.closeM) {
            for (bool edges : grid.memberEdges) {
              SweepPoint p;
              p.config = base;
              p.config.minSeparationM = sep;
              p.config.ratio = ratio;
              p.config.minMatchesSameRoom = minMatches;
              p.config.matchMembers = members;
              p.config.closeM = close;
              p.config.memberEdges = edges;
              p.config.validate();
              points.push_back(p);
            }
          }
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
    // Harmonic mean: none of the three scores may be traded away for the others.
    const double r = sc.roomRecall, q = sc.onePerRoomPrecision, f = sc.adjacencyF1;
    points[i].objective = r > 0 && q > 0 && f > 0 ? 3.0 / (1.0 / r + 1.0 / q + 1.0 / f) : 0.0;
    if (points[i].objective > points[best].objective) best = i;
  }
  const ImageBuilderConfig chosen = points[best].config;
  if (all != nullptr) *all = std::move(points);
  return chosen;
}

}  // namespace winnav::knowledge
