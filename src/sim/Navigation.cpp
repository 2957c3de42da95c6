#include "winnav/sim/Navigation.h"

#include <algorithm>
#include <cmath>

#include "winnav/core/Angles.h"

namespace winnav::sim {
namespace {

float angularDistance(const NavigableLocation& loc) {
  return std::sqrt(loc.relHeadingRad * loc.relHeadingRad +
                   loc.relElevationRad * loc.relElevationRad);
}

}  // namespace

void computeNavigable(const graph::NavGraph& graph, graph::NodeId node, double headingRad,
                      double elevationRad, const CameraConfig& camera,
                      std::vector<NavigableLocation>& out) {
  out.clear();
  out.push_back({node, 0.f, 0.f, 0.f});
  // The reference stores positions as cv::Point3f and works on glm float vectors.
  const graph::Vec3& here = graph.position(node);
  const float cx = static_cast<float>(here.x), cy = static_cast<float>(here.y),
              cz = static_cast<float>(here.z);
  const double adjusted = kPi / 2.0 - headingRad;
  const float dirX = static_cast<float>(std::cos(adjusted));
  const float dirY = static_cast<float>(std::sin(adjusted));
  const double cosHalfHfov = std::cos(camera.halfHfovRad());
  for (const graph::NodeId other : graph.neighbours(node)) {
    const graph::Vec3& there = graph.position(other);
    const float ox = static_cast<float>(there.x) - cx;
    const float oy = static_cast<float>(there.y) - cy;
    const float oz = static_cast<float>(there.z) - cz;
    const float horizontal = std::sqrt(ox * ox + oy * oy);
    if (camera.restrictedNavigation && horizontal > 0.f) {
      const float dot = (ox / horizontal) * dirX + (oy / horizontal) * dirY;
      if (dot < cosHalfHfov) continue;
    }
    double relHeading = static_cast<double>(std::atan2(ox, oy)) - headingRad;
    while (relHeading > kPi) relHeading -= kTwoPi;
    while (relHeading < -kPi) relHeading += kTwoPi;
    const double relElevation = static_cast<double>(std::atan2(oz, horizontal)) - elevationRad;
    out.push_back({other, static_cast<float>(relHeading), static_cast<float>(relElevation),
                   std::sqrt(ox * ox + oy * oy + oz * oz)});
  }
  std::stable_sort(out.begin() + 1, out.end(),
                   [](const NavigableLocation& a, const NavigableLocation& b) {
                     return angularDistance(a) < angularDistance(b);
                   });
}

void computeCandidates(const graph::NavGraph& graph, graph::NodeId node, const CameraConfig& camera,
                       std::vector<Candidate>& out) {
  out.clear();
  std::vector<NavigableLocation> locations;
  for (int32_t ix = 0; ix < kNumViews; ++ix) {
    const double viewHeading = viewHeadingRad(ix);
    const double viewElevation = viewElevationRad(ix);
    computeNavigable(graph, node, viewHeading, viewElevation, camera, locations);
    for (size_t j = 1; j < locations.size(); ++j) {
      const NavigableLocation& loc = locations[j];
      const float distance = angularDistance(loc);
      auto existing = std::find_if(out.begin(), out.end(),
                                   [&](const Candidate& c) { return c.node == loc.node; });
      if (existing != out.end() && !(distance < existing->angularDistanceRad)) continue;
      Candidate cand;
      cand.node = loc.node;
      cand.pointId = ix;
      cand.navIndex = static_cast<int32_t>(j);
      cand.headingRad = static_cast<float>(viewHeading + loc.relHeadingRad);
      cand.elevationRad = static_cast<float>(viewElevation + loc.relElevationRad);
      cand.angularDistanceRad = distance;
      if (existing == out.end()) {
        out.push_back(cand);
      } else {
        *existing = cand;  // keeps its place: order of first appearance
      }
    }
  }
}

}  // namespace winnav::sim
