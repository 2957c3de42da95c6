#pragma once
/// Navigable locations of a state, exactly as the Matterport3D Simulator computes them, and
/// the HAMT/TD-STP candidate list built from them.
#include <cstdint>
#include <vector>

#include "winnav/graph/NavGraph.h"
#include "winnav/sim/Views.h"

namespace winnav::sim {

/// One entry of the simulator's navigableLocations. Angles are relative to the camera
/// (rel heading positive clockwise, wrapped to [−π, π]; rel elevation = atan2(dz, horizontal
/// distance) − camera elevation); distance is 3-D, metres. Computed in float32 like the
/// reference implementation.
struct NavigableLocation {
  graph::NodeId node = graph::kInvalidNode;
  float relHeadingRad = 0;
  float relElevationRad = 0;
  float relDistanceM = 0;
};

/// Writes the navigable locations of (node, camera heading, camera elevation) into `out`
/// (cleared first): index 0 is the current node ("stay", all relative values 0); then every
/// neighbour inside the horizontal field of view (cos of the horizontal angle ≥ cos(half
/// HFOV); elevation never filters), sorted by sqrt(relHeading² + relElevation²). Ties keep
/// graph order (the reference's std::sort leaves them unspecified). A neighbour straight
/// above or below (zero horizontal distance) counts as inside every field of view.
void computeNavigable(const graph::NavGraph& graph, graph::NodeId node, double headingRad,
                      double elevationRad, const CameraConfig& camera,
                      std::vector<NavigableLocation>& out);

/// One candidate of the HAMT/TD-STP `make_candidate` list: a reachable neighbour attached to
/// the view that sees it with the smallest angular distance (ties: the earliest view).
struct Candidate {
  graph::NodeId node = graph::kInvalidNode;
  int32_t pointId = 0;           ///< view index 0..35 the candidate is attached to
  int32_t navIndex = 0;          ///< its index in that view's navigable list (≥ 1)
  float headingRad = 0;          ///< view heading − base heading + rel heading (not wrapped)
  float elevationRad = 0;        ///< view elevation + rel elevation (absolute)
  float angularDistanceRad = 0;  ///< sqrt(relHeading² + relElevation²) in that view
};

/// Builds the candidate list of `node` with base heading 0 by sweeping the 36 views from view
/// 0 to 35, in order of first appearance in the sweep.
void computeCandidates(const graph::NavGraph& graph, graph::NodeId node, const CameraConfig& camera,
                       std::vector<Candidate>& out);

}  // namespace winnav::sim
