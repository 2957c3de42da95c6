#include "winnav/world/Camera.h"

#include <cmath>

namespace winnav::world {
namespace {

// Camera axes in the world frame: forward f, right r, up w.
void axes(double heading, double elevation, double f[3], double r[3], double w[3]) {
  const double ch = std::cos(heading), sh = std::sin(heading);
  const double ce = std::cos(elevation), se = std::sin(elevation);
  f[0] = sh * ce; f[1] = ch * ce; f[2] = se;
  r[0] = ch;      r[1] = -sh;     r[2] = 0;
  w[0] = -sh * se; w[1] = -ch * se; w[2] = ce;
}

}  // namespace

double ViewCamera::focalPx() const { return 0.5 * heightPx / std::tan(0.5 * vfovRad); }

std::array<double, 3> ViewCamera::rayDirection(double headingRad, double elevationRad, double u,
                                               double v) const {
  double f[3], r[3], w[3];
  axes(headingRad, elevationRad, f, r, w);
  const double fp = focalPx();
  const double x = (u - 0.5 * widthPx) / fp;
  const double y = (0.5 * heightPx - v) / fp;
  std::array<double, 3> d{f[0] + x * r[0] + y * w[0], f[1] + x * r[1] + y * w[1],
                          f[2] + x * r[2] + y * w[2]};
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (double& c : d) c /= n;
  return d;
}

bool ViewCamera::project(double headingRad, double elevationRad,
                         const std::array<double, 3>& offset, double& u, double& v,
                         double& depth) const {
  double f[3], r[3], w[3];
  axes(headingRad, elevationRad, f, r, w);
  depth = offset[0] * f[0] + offset[1] * f[1] + offset[2] * f[2];
  if (depth <= 0.01) return false;
  const double x = offset[0] * r[0] + offset[1] * r[1] + offset[2] * r[2];
  const double y = offset[0] * w[0] + offset[1] * w[1] + offset[2] * w[2];
  const double fp = focalPx();
  u = 0.5 * widthPx + fp * x / depth;
  v = 0.5 * heightPx - fp * y / depth;
  return true;
}

}  // namespace winnav::world
