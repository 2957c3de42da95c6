#pragma once
/// Learning curves: two series over the same steps (epochs), each on its own y axis.
#include <filesystem>
#include <string>
#include <vector>

#include "winnav/viz/RoomColours.h"

namespace winnav::viz {

/// One series of drawCurves: a value per step, drawn as dots joined by lines.
struct Curve {
  std::string label;           ///< written above the plot in the series' colour
  std::vector<double> values;  ///< one per step, step 1 first
  Rgb colour{0, 0, 0};
  /// Top of the series' y axis (the bottom is 0; values are clamped into the axis); 0 means
  /// 1.1 × the largest value (at least 1e-9).
  double axisMax = 0;
};

/// A 640×400 RGB PNG: `left` on the left axis, `right` on the right one, both with five ticks
/// ("%.2f"), the steps numbered 1..n along x under `xLabel`. Throws Error when the series are
/// empty or of different lengths, or naming the file when it cannot be written.
void drawCurves(const Curve& left, const Curve& right, const std::string& xLabel,
                const std::filesystem::path& png);

}  // namespace winnav::viz
