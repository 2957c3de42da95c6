#pragma once
/// The Matterport3D Simulator's 36 discretized views, shared by every module: index =
/// 12·elevationLevel + headingStep; elevation levels −30°, 0°, +30° (0, 1, 2); heading steps
/// of 30° from +y towards +x. The horizon row is views 12..23.
#include <cmath>
#include <cstdint>

#include "winnav/core/Angles.h"

namespace winnav {

constexpr int32_t kNumViews = 36;
constexpr int32_t kHeadingCount = 12;      ///< heading steps per elevation level
constexpr int32_t kElevationLevels = 3;
constexpr int32_t kHorizonFirstView = 12;  ///< first view of the horizon row
constexpr double kViewIncrementRad = kPi / 6.0;  ///< 30°

/// Heading of view `ix`, radians in [0, 2π).
inline double viewHeadingRad(int32_t ix) { return (ix % kHeadingCount) * kViewIncrementRad; }
/// Elevation of view `ix`: −30°, 0° or +30° in radians.
inline double viewElevationRad(int32_t ix) { return (ix / kHeadingCount - 1) * kViewIncrementRad; }

/// The one rounding rule from a heading to its step: the heading wrapped to [0, 2π), then the
/// nearest 30° step (halves away from zero), 12 wrapping to 0. Any finite heading.
inline int32_t headingStep(double headingRad) {
  long step = std::lround(wrapTwoPi(headingRad) / kViewIncrementRad);
  if (step == kHeadingCount) step = 0;
  return static_cast<int32_t>(step);
}

/// The heading of headingStep(headingRad): the heading snapped to the view grid, [0, 2π).
inline double snapHeadingRad(double headingRad) { return headingStep(headingRad) * kViewIncrementRad; }

/// An angle wrapped into (−π, π] (the signed difference of two headings).
inline double wrapPi(double rad) { return std::atan2(std::sin(rad), std::cos(rad)); }

}  // namespace winnav
