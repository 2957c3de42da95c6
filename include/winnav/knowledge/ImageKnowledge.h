#pragma once
/// Locality Knowledge from images (paper III-C, the HM3D procedure), run on rendered procedural
/// houses as if their room labels were unknown:
///  1. candidates: the graph's viewpoints thinned greedily (file order) so that no two on the
///     same floor (|dz| < 1.5 m) are closer than minSeparationM along the graph (geodesic);
///  2. each candidate's 12 horizon views are rendered, converted to grey and described with
///     OpenCV ORB; two candidates' panoramas are matched with a brute-force Hamming k = 2
///     search over the pooled descriptors of all 12 views, Lowe's ratio test, and a geometric
///     check per view pair (a homography found by RANSAC on the pair's matches; a view pair
///     counts when it has at least minInliers inliers). The verified match count of a
///     candidate pair is the sum of the inliers of its counting view pairs;
///  3. candidates are processed by decreasing number of verified matches with all others (the
///     most central panorama of a room first; ties by file order): a candidate that shares at
///     least minMatchesSameRoom verified matches with an already kept summary viewpoint (with
///     matchMembers: with any candidate already given a room) is the same room and is dropped
///     (it and the viewpoints thinned out in step 1, which go to their nearest candidate,
///     become members of that room);
///  4. relations between kept summaries a, b on the same floor: close ones (geodesic ≤ closeM)
///     with at most maxMatchesOccluded matches are neighbouring but occluded (connected, not
///     visible), close ones with more are connected and visible; far ones with at least
///     minMatchesNavigable matches are mutually navigable (navigable, visible); with
///     memberEdges, two rooms whose members share a navigable edge of the graph are connected
///     too (visible when the two members see each other by ORB). Geodesic distance from the
///     graph (NavGraph), bearing from a's position towards b's (radians from +y towards +x);
///  5. room type of each summary viewpoint from the classifier on its 36 rendered views.
/// Everything is deterministic: the same house, graph, config and classifier give the same
/// knowledge whatever the thread count.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "winnav/core/EnumNames.h"
#include "winnav/core/Fields.h"
#include "winnav/io/Connectivity.h"
#include "winnav/knowledge/Knowledge.h"
#include "winnav/world/House.h"
#include "winnav/world/Renderer.h"

namespace winnav::io {
struct RoomLabels;
}

namespace winnav::knowledge {

/// How a ratio-test match between two panoramas is verified.
enum class GeometricCheck {
  /// A homography per view pair found by RANSAC (image-only; planar surfaces).
  kHomography,
  /// The robot's own pose and depth: a keypoint of one panorama is lifted to 3-D with its
  /// depth, projected into the other panorama's view facing it, kept only where that view's
  /// depth shows the same surface (not hidden behind a wall), and matched only against
  /// keypoints within guideRadiusPx of the projection (guided matching).
  kDepth,
};
inline const NameTable<GeometricCheck, 2>& names(GeometricCheck) {
  static constexpr NameTable<GeometricCheck, 2> kNames{
      {{GeometricCheck::kDepth, "depth"}, {GeometricCheck::kHomography, "homography"}}};
  return kNames;
}

/// Thresholds and sizes of the image-based builder; recorded in KnowledgeSet::parameters.
/// Defaults of minSeparationM, ratio, minMatchesSameRoom, matchMembers, closeM and memberEdges
/// are the sweep's choice on the default world (`winnav knowledge build --from images --sweep`:
/// 60 train houses, 672 grid points): room recall 0.894, one-per-room precision 0.779,
/// adjacency F1 0.731 there.
struct ImageBuilderConfig {
  double sampleSpacingM = 1.0;        ///< equidistant sampling of the graph's viewpoints
  double minSeparationM = 2.0;        ///< candidates at least this far apart (same floor)
  int32_t minMatchesSameRoom = 300;   ///< verified matches that make two candidates one room
  double ratio = 0.9;                 ///< Lowe ratio test, best / second best distance
  int32_t minInliers = 8;             ///< homography inliers for a view pair to count
  double ransacThresholdPx = 3.0;     ///< reprojection error of a homography inlier, pixels
  int32_t ransacIterations = 200;     ///< RANSAC hypotheses per view pair (seeded, deterministic)
  double closeM = 4.0;                ///< geodesic distance below which two rooms are neighbours
  int32_t maxMatchesOccluded = 10;    ///< close pairs with at most this many: occluded
  int32_t minMatchesNavigable = 15;   ///< far pairs with at least this many: navigable
  double maxPairM = 8.0;              ///< pairs further apart (Euclidean) are never matched
  bool memberEdges = true;            ///< rooms whose members share a graph edge are connected
  /// Compare a candidate with every member (kept or dropped) of the rooms found so far, not
  /// only with their summaries: same-room evidence chains through the room.
  bool matchMembers = false;
  int32_t orbFeatures = 500;          ///< cv::ORB nfeatures per view
  int32_t renderWidthPx = 160, renderHeightPx = 120;  ///< render size (the CNN's 2× size)
  int32_t threads = 2;                ///< rendering and matching threads
  GeometricCheck geometricCheck = GeometricCheck::kDepth;
  double guideRadiusPx = 4.0;         ///< kDepth: search radius around the projection
  int32_t maxHammingDistance = 64;    ///< kDepth: largest descriptor distance of a match
  double depthTolerance = 0.1;        ///< kDepth: relative depth disagreement of a visible point
  /// Every field but threads, which changes no result and is not recorded.
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("sampleSpacingM", "equidistant sampling of the graph's viewpoints, metres").atLeast(0),
          c.sampleSpacingM);
    visit(Field("minSeparationM", "candidates at least this far apart, metres").atLeast(0), c.minSeparationM);
    visit(Field("minMatchesSameRoom", "verified matches that make two candidates one room").atLeast(1),
          c.minMatchesSameRoom);
    visit(Field("ratio", "Lowe ratio test").above(0).atMost(1), c.ratio);
    visit(Field("minInliers", "homography inliers for a view pair to count").atLeast(4), c.minInliers);
    visit(Field("ransacThresholdPx", "reprojection error of a homography inlier, pixels").above(0),
          c.ransacThresholdPx);
    visit(Field("ransacIterations", "RANSAC hypotheses per view pair").atLeast(1), c.ransacIterations);
    visit(Field("closeM", "geodesic distance below which two rooms are neighbours, metres").atLeast(0), c.closeM);
    visit(Field("maxMatchesOccluded", "close pairs with at most this many matches are occluded").atLeast(0),
          c.maxMatchesOccluded);
    visit(Field("minMatchesNavigable", "far pairs with at least this many matches are navigable").atLeast(1),
          c.minMatchesNavigable);
    visit(Field("maxPairM", "pairs further apart are never matched, metres").above(0), c.maxPairM);
    visit(Field("memberEdges", "rooms whose members share a graph edge are connected"), c.memberEdges);
    visit(Field("matchMembers", "compare a candidate with every member of the rooms found so far"),
          c.matchMembers);
    visit(Field("orbFeatures", "ORB keypoints per view").atLeast(10), c.orbFeatures);
    visit(Field("renderWidthPx", "render width, pixels").in(32, 4096), c.renderWidthPx);
    visit(Field("renderHeightPx", "render height, pixels").in(32, 4096), c.renderHeightPx);
    visit(Field("geometricCheck", "match verification").flag("--check"), c.geometricCheck);
    visit(Field("guideRadiusPx", "depth check: search radius around the projection, pixels").above(0).atMost(64),
          c.guideRadiusPx);
    visit(Field("maxHammingDistance", "depth check: largest descriptor distance of a match").in(0, 256),
          c.maxHammingDistance);
    visit(Field("depthTolerance", "depth check: relative depth disagreement of a visible point").atLeast(0),
          c.depthTolerance);
  }
  /// Throws Error naming the field for a value out of range.
  void validate() const;
  /// All fields as JSON (KnowledgeSet::parameters).
  io::Json toJson() const;
};

/// Room type of a panorama from its 36 rendered views (view index order): (region code,
/// confidence in [0, 1]).
using PanoramaClassifier =
    std::function<std::pair<std::string, double>(const std::vector<world::ViewImage>& views36)>;
/// Batched form: one result per panorama, in order. Preferred by buildFromImages when given.
using PanoramaBatchClassifier = std::function<std::vector<std::pair<std::string, double>>(
    const std::vector<std::vector<world::ViewImage>>& panoramas)>;
using KnowledgeProgressFn = std::function<void(const std::string&)>;

/// Verified ORB match counts between viewpoints of one scan, for one or more ratio-test
/// thresholds, computed once and reused by the builder and the threshold sweep.
struct MatchTable {
  std::vector<double> ratios;          ///< the ratio thresholds, one table each
  std::vector<int32_t> candidates;     ///< NavGraph node ids (included viewpoints, file order)
  /// counts[r][i * n + j] (n = candidates.size(), i < j, symmetric copy filled): verified
  /// matches of candidates i, j under ratios[r]; −1 where the pair was not matched (other
  /// floor or further than maxPairM).
  std::vector<std::vector<int32_t>> counts;
};

/// Candidate viewpoints of step 1, as NavGraph node ids (indices of the included viewpoints in
/// file order).
std::vector<int32_t> sampleCandidates(const io::ScanConnectivity& graph, double sampleSpacingM,
                                      double minSeparationM);

/// Renders and matches `candidates` of the house (steps 2), for every ratio of `ratios`.
MatchTable matchCandidates(const world::House& house, const io::ScanConnectivity& graph,
                           const std::vector<int32_t>& candidates,
                           const std::vector<double>& ratios, const ImageBuilderConfig& config);

/// Steps 3-5 from a precomputed table (its candidates must include those of config's
/// minSeparationM, its ratios config.ratio). `roomTypes` (may be empty: type "-") gives the
/// room type of a kept summary viewpoint index. Throws Error for a table that does not fit.
SceneKnowledge assembleKnowledge(
    const io::ScanConnectivity& graph, const MatchTable& table, const ImageBuilderConfig& config,
    const std::function<std::pair<std::string, double>(int32_t viewpoint)>& roomTypes);

/// The whole procedure on one house. `house` is used for rendering only (never its rooms'
/// types or extents as labels). Throws Error for a bad config or an empty graph.
SceneKnowledge buildSceneFromImages(const world::House& house, const io::ScanConnectivity& graph,
                                    const ImageBuilderConfig& config,
                                    const PanoramaClassifier& classifier);

/// Every scan of the root (connectivity/scans.txt, or `scans` when not empty) of a procedural
/// world (houses/<scan>.json for rendering). KnowledgeSet::source is "images" and parameters
/// the config. `batch` (may be empty) is used instead of `classifier` when given.
KnowledgeSet buildFromImages(const std::filesystem::path& root, const ImageBuilderConfig& config,
                             const PanoramaClassifier& classifier,
                             const std::vector<std::string>& scans = {},
                             const KnowledgeProgressFn& progress = {},
                             const PanoramaBatchClassifier& batch = {});

/// Quality of built knowledge against the generator's ground truth. Rooms = region instances
/// (region_index of regions/vp2room_label.json) with at least one viewpoint; two rooms are
/// connected when a navigable (unobstructed) edge joins viewpoints of both.
struct KnowledgeScore {
  double roomRecall = 0;           ///< true rooms holding at least one summary viewpoint
  double onePerRoomPrecision = 0;  ///< summaries that are the only summary of their true room
  double typeAccuracy = 0;         ///< summaries whose type equals their true room's type
  /// Related predicted pairs mapped to true room pairs (deduplicated; pairs of summaries in the
  /// same true room are not adjacency claims and are left out) against connected true pairs.
  double adjacencyPrecision = 0, adjacencyRecall = 0, adjacencyF1 = 0;
  int64_t rooms = 0, summaries = 0;
  // Counts, so that scores of several scans add up (micro average, see addScore).
  int64_t roomsFound = 0, summariesAlone = 0, summariesTypeCorrect = 0;
  int64_t predictedPairs = 0, truePairs = 0, correctPairs = 0;
};

/// Scores one scan: `graph` its connectivity, `labels` the root's room labels. Summary
/// viewpoints without a label count as wrong. Throws Error when the scan has no labels.
KnowledgeScore scoreKnowledge(const SceneKnowledge& built, const io::ScanConnectivity& graph,
                              const io::RoomLabels& labels);
/// Adds the counts of `part` to `total` and recomputes total's ratios.
void addScore(KnowledgeScore& total, const KnowledgeScore& part);
/// Micro-averaged score of every scan of `set` present in the root.
KnowledgeScore scoreKnowledgeSet(const KnowledgeSet& set, const std::filesystem::path& root);

/// Verified match counts of candidate pairs (same floor, within maxPairM) of the given scans,
/// split by whether the generator's labels put both candidates in the same room: how well the
/// matcher separates "same room" from "other room" (the limit of the room scores).
struct MatchEvidence {
  std::vector<int32_t> sameRoom, otherRoom;
};
MatchEvidence collectMatchEvidence(const std::filesystem::path& root,
                                   const std::vector<std::string>& scans,
                                   const ImageBuilderConfig& config);

/// One grid point of the sweep and its score on the sweep's houses.
struct SweepPoint {
  ImageBuilderConfig config;
  KnowledgeScore score;
  /// Harmonic mean of roomRecall, onePerRoomPrecision and adjacencyF1.
  double objective = 0;
};

/// Grid of the sweep (every combination).
struct SweepGrid {
  std::vector<int32_t> minMatchesSameRoom{100, 160, 200, 250, 300, 400, 500};
  std::vector<double> ratio{0.8, 0.9};
  std::vector<double> minSeparationM{2.0, 2.5, 3.0};
  std::vector<bool> matchMembers{false, true};
  std::vector<double> closeM{0.0, 3.0, 4.0, 5.0};
  std::vector<bool> memberEdges{false, true};
};

/// Chooses thresholds for the best coverage on `trainScans` of the root: for every grid point,
/// builds the knowledge of every scan (room types are not needed and not computed) and scores
/// it against the labels; returns the config with the best objective (ties: the earlier grid
/// point). `all` (may be null) receives every grid point. Throws Error for an empty grid or
/// scan list.
ImageBuilderConfig sweepThresholds(const std::filesystem::path& root,
                                   const std::vector<std::string>& trainScans,
                                   const ImageBuilderConfig& base, const SweepGrid& grid = {},
                                   std::vector<SweepPoint>* all = nullptr,
                                   const KnowledgeProgressFn& progress = {});

}  // namespace winnav::knowledge
