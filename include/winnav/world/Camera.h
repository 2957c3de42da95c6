#pragma once
/// Matterport3D camera geometry for the 36 discretized views: a pinhole camera with vertical
/// field of view 60° and a 4:3 image, heading measured from +y towards +x, elevation up.
/// Image coordinates: u to the right, v down, origin at the top-left pixel corner.
#include <array>
#include <cstdint>

#include "winnav/core/Angles.h"

namespace winnav::world {

struct ViewCamera {
  int32_t widthPx = 160;
  int32_t heightPx = 120;
  double vfovRad = kPi / 3.0;

  /// Focal length in pixels: (heightPx / 2) / tan(vfov / 2).
  double focalPx() const;
  /// World-frame unit direction of the ray through pixel centre (u + 0.5, v + 0.5) of a view
  /// with the given heading and elevation.
  std::array<double, 3> rayDirection(double headingRad, double elevationRad, double u,
                                     double v) const;
  /// Projects a world-frame offset (point − camera position) into the view. Returns false when
  /// the point is behind the camera (depth ≤ 1 cm); else writes pixel coordinates (may lie
  /// outside the image) and the depth along the optical axis.
  bool project(double headingRad, double elevationRad, const std::array<double, 3>& offset,
               double& u, double& v, double& depth) const;
};

}  // namespace winnav::world
