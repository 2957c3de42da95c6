#pragma once
/// The extent rule of the Matterport3D Locality Map ground truth (LabelRule::kExtent,
/// knowledge/LocalityMap.h): each labelled room (a region instance) is the convex hull of the
/// floor positions of its labelled viewpoints and of the REVERIE objects in it, grown by
/// kExtentMarginM; a cell takes the room whose extent holds it, and the nearest-viewpoint rule
/// where none does.
#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/io/RoomLabels.h"
#include "winnav/knowledge/LocalityMap.h"

namespace winnav::world {
struct DescribedScan;
}

namespace winnav::knowledge {

/// A room's extent reaches this far beyond the convex hull of its points, metres.
constexpr double kExtentMarginM = 0.5;

/// A labelled room as the extent rule sees it: its type, the lowest and highest camera
/// heights of its viewpoints (a staircase spans floors), and the floor positions (x, y) of its
/// viewpoints and of the objects in it.
struct RoomExtent {
  int8_t type = kCellUnknown;
  double zMin = 0, zMax = 0;
  std::vector<std::array<double, 2>> points;
  std::vector<std::array<double, 2>> hull;  ///< convexHull(points)
};

/// The convex hull of `points`, counter-clockwise, without repeated or collinear points (one
/// point or a segment's two ends when that is all there is).
std::vector<std::array<double, 2>> convexHull(std::vector<std::array<double, 2>> points);

/// The rooms of a Matterport3D scan described by world::describeMatterportScan: per room the
/// viewpoints v with useViewpoint[v] (the labelled ones: the description also places
/// unlabelled viewpoints, by a guess) and its objects (each in the room of the nearest
/// viewpoint that sees it).
std::vector<RoomExtent> roomExtents(const world::DescribedScan& scan, const std::vector<bool>& useViewpoint);

/// Distance from (x, y) to the region a convex hull encloses (0 inside or on it).
double distanceToHull(const std::vector<std::array<double, 2>>& hull, double x, double y);

/// Extent ground truth: a cell takes the type of the room of the agent's floor (z within
/// 1.5 m of [zMin, zMax]) whose hull lies within kExtentMarginM of the cell centre, the
/// nearest hull first and, where the centre is inside several, the room with the nearest
/// point. A cell no extent reaches takes the nearest rule of localityMapFromLabels over
/// `viewpoints`.
std::vector<int8_t> localityMapFromExtents(const std::vector<RoomExtent>& rooms,
                                           const std::vector<LabelledPoint>& viewpoints, double x, double y,
                                           double z, double headingRad, const LocalityMapConfig& config);

/// REVERIE's objects of some scans (BBox files and objpos.json), for the extent rule.
struct ScanObjects {
  std::unordered_map<std::string, std::vector<io::ViewpointObjects>> byScan;
  io::ObjectPositions positions;
};
/// The objects of `scans` where the root has REVERIE's BBox folder and objpos.json; none
/// otherwise (extents then come from the viewpoints alone).
ScanObjects loadScanObjects(const io::DatasetPaths& paths, const std::vector<std::string>& scans);

/// The ground truth of one labelled scan (Matterport3D) by config.labels: its labelled
/// viewpoints and, for the extent rule, its room extents (roomExtents of the scan described
/// with its objects).
class LabelledScan {
 public:
  LabelledScan(const io::ScanConnectivity& conn, const io::RoomLabels& labels, const ScanObjects& objects,
               const LocalityMapConfig& config);
  /// The map [grid·grid] of an agent at (x, y, z) facing headingRad.
  std::vector<int8_t> map(double x, double y, double z, double headingRad) const;

 private:
  LocalityMapConfig config_;
  std::vector<LabelledPoint> viewpoints_;
  std::vector<RoomExtent> rooms_;
};

}  // namespace winnav::knowledge
