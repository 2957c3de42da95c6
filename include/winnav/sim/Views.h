#pragma once
/// The Matterport3D Simulator's discretized views on a navigation graph: snapping a pose to
/// one of the 36 views and turning between them. The view grid itself (index =
/// 12·elevationLevel + headingStep, view headings and elevations, the heading rounding rule)
/// is core/ViewGrid.h.
#include <cstdint>

#include "winnav/core/Angles.h"
#include "winnav/core/Fields.h"
#include "winnav/core/ViewGrid.h"
#include "winnav/graph/NavGraph.h"

namespace winnav::sim {

/// Camera of the simulator; only the horizontal field of view matters without rendering.
struct CameraConfig {
  int32_t widthPx = 640;
  int32_t heightPx = 480;
  double vfovRad = kPi / 3.0;  // 60°
  /// Matterport3D "restricted navigation": only neighbours inside the horizontal field of view
  /// are navigable. Off: every neighbour, in every view.
  bool restrictedNavigation = true;
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("widthPx", "image width, pixels").atLeast(1), c.widthPx);
    visit(Field("heightPx", "image height, pixels").atLeast(1), c.heightPx);
    visit(Field("vfovRad", "vertical field of view, radians").above(0).below(kPi), c.vfovRad);
    visit(Field("restrictedNavigation", "only neighbours inside the horizontal field of view are navigable"),
          c.restrictedNavigation);
  }
  /// Half of the horizontal field of view, VFOV·W/H/2 (40° for the default camera).
  double halfHfovRad() const { return vfovRad * widthPx / heightPx / 2.0; }
  /// Throws Error for a non-positive size, a vfov outside (0, π), or (restricted navigation)
  /// a horizontal half field of view under 15°, which would leave neighbours between two
  /// views that no view sees.
  void validate() const;
};

/// A discretized agent state: node, heading and elevation snapped to one of the 36 views.
struct ViewState {
  graph::NodeId node = graph::kInvalidNode;
  double headingRad = 0;    ///< [0, 2π), a multiple of 30°
  double elevationRad = 0;  ///< −30°, 0° or +30°
  int32_t viewIndex = 12;
};

/// The simulator's newEpisode with discretized views: heading snapped to its view step by
/// headingStep (core/ViewGrid.h); elevation snapped to the nearest level (boundaries at ±15° belong to
/// the horizon level). Throws Error for a NaN or infinite angle.
ViewState snapToView(graph::NodeId node, double headingRad, double elevationRad);

/// The simulator's discretized turn: headingSign < 0 / 0 / > 0 turns left / none / right by one
/// step (wrapping); elevationSign moves one level down / none / up, and does nothing at the
/// lowest / highest level.
ViewState turn(const ViewState& state, int headingSign, int elevationSign);

}  // namespace winnav::sim
