#include "winnav/sim/Views.h"

#include <cmath>

#include "winnav/core/Angles.h"
#include "winnav/core/Error.h"

namespace winnav::sim {

void CameraConfig::validate() const {
  validateFields(*this, "camera");
  // Views are 30° apart: with a half field of view under 15° a neighbour between two view
  // headings is seen by no view, so it could never be a candidate.
  WINNAV_CHECK(!restrictedNavigation || halfHfovRad() >= kViewIncrementRad / 2.0,
               "camera: horizontal half field of view vfov*width/height/2 = ", halfHfovRad(),
               " rad leaves gaps between the 30° views (needs >= ", kViewIncrementRad / 2.0,
               " rad); widen vfov or turn restricted navigation off");
}

ViewState snapToView(graph::NodeId node, double headingRad, double elevationRad) {
  WINNAV_CHECK(std::isfinite(headingRad) && std::isfinite(elevationRad),
               "heading and elevation must be finite numbers, got heading ", headingRad,
               ", elevation ", elevationRad);
  ViewState s;
  s.node = node;
  const int32_t step = headingStep(headingRad);
  s.headingRad = static_cast<double>(step) * kViewIncrementRad;
  int32_t level = 1;
  if (elevationRad < -kViewIncrementRad / 2.0) {
    level = 0;
  } else if (elevationRad > kViewIncrementRad / 2.0) {
    level = 2;
  }
  s.elevationRad = (level - 1) * kViewIncrementRad;
  s.viewIndex = level * kHeadingCount + step;
  return s;
}

ViewState turn(const ViewState& state, int headingSign, int elevationSign) {
  ViewState s = state;
  int32_t step = s.viewIndex % kHeadingCount;
  int32_t level = s.viewIndex / kHeadingCount;
  if (headingSign != 0) step = (step + (headingSign > 0 ? 1 : kHeadingCount - 1)) % kHeadingCount;
  if (elevationSign > 0 && level < kElevationLevels - 1) ++level;
  if (elevationSign < 0 && level > 0) --level;
  s.viewIndex = level * kHeadingCount + step;
  s.headingRad = viewHeadingRad(s.viewIndex);
  s.elevationRad = viewElevationRad(s.viewIndex);
  return s;
}

}  // namespace winnav::sim
