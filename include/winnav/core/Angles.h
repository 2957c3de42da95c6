#pragma once
/// Angle helpers in the Matterport3D convention: heading in radians from +y towards +x (turning
/// right is positive), elevation in radians above the horizon.
#include <cmath>

namespace winnav {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

constexpr double degToRad(double deg) { return deg * kPi / 180.0; }

/// Wraps an angle into [0, 2π).
inline double wrapTwoPi(double rad) {
  double r = std::fmod(rad, kTwoPi);
  if (r < 0) r += kTwoPi;
  if (r >= kTwoPi) r = 0;  // fmod of a tiny negative can round up to 2π
  return r;
}

}  // namespace winnav
