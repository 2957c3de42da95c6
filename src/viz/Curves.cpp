#include "winnav/viz/Curves.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "Draw.h"
#include "winnav/core/Error.h"

namespace winnav::viz {

namespace {

double axisTop(const Curve& c) {
  if (c.axisMax > 0) return c.axisMax;
  return std::max(1e-9, *std::max_element(c.values.begin(), c.values.end())) * 1.1;
}

}  // namespace

void drawCurves(const Curve& left, const Curve& right, const std::string& xLabel,
                const std::filesystem::path& png) {
  WINNAV_CHECK(!left.values.empty() && left.values.size() == right.values.size(), png.string(),
               ": curves need the same number (> 0) of values, got ", left.values.size(), " and ",
               right.values.size());
  const int W = 640, H = 400, leftPx = 70, rightPx = 70, top = 40, bottom = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const int pw = W - leftPx - rightPx, ph = H - top - bottom;
  const cv::Scalar black(0, 0, 0), grey(220, 220, 220);
  const cv::Scalar leftColour = bgr(left.colour), rightColour = bgr(right.colour);
  const double leftMax = axisTop(left), rightMax = axisTop(right);
  const size_t n = left.values.size();
  auto xAt = [&](size_t i) {
    return leftPx + (n <= 1 ? pw / 2
                            : static_cast<int>(std::lround(pw * static_cast<double>(i) /
                                                           static_cast<double>(n - 1))));
  };
  auto yAt = [&](double v, double vmax) {
    return top + ph - static_cast<int>(std::lround(ph * std::clamp(v / vmax, 0.0, 1.0)));
  };
  for (int k = 0; k <= 4; ++k) {
    const int y = top + ph - ph * k / 4;
    cv::line(img, {leftPx, y}, {leftPx + pw, y}, grey, 1);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", leftMax * k / 4);
    cv::putText(img, buf, {5, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, leftColour, 1, cv::LINE_AA);
    std::snprintf(buf, sizeof buf, "%.2f", rightMax * k / 4);
    cv::putText(img, buf, {leftPx + pw + 8, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, rightColour, 1,
                cv::LINE_AA);
  }
  cv::line(img, {leftPx, top}, {leftPx, top + ph}, black, 1);
  cv::line(img, {leftPx + pw, top}, {leftPx + pw, top + ph}, black, 1);
  cv::line(img, {leftPx, top + ph}, {leftPx + pw, top + ph}, black, 1);
  for (size_t i = 0; i < n; ++i) {
    cv::putText(img, std::to_string(i + 1), {xAt(i) - 4, top + ph + 18}, cv::FONT_HERSHEY_SIMPLEX,
                0.4, black, 1, cv::LINE_AA);
  }
  const std::vector<double>&a = left.values, &b = right.values;
  for (size_t i = 0; i < n; ++i) {
    const cv::Point pl(xAt(i), yAt(a[i], leftMax)), pr(xAt(i), yAt(b[i], rightMax));
    cv::circle(img, pl, 3, leftColour, -1, cv::LINE_AA);
    cv::circle(img, pr, 3, rightColour, -1, cv::LINE_AA);
    if (i > 0) {
      cv::line(img, {xAt(i - 1), yAt(a[i - 1], leftMax)}, pl, leftColour, 2, cv::LINE_AA);
      cv::line(img, {xAt(i - 1), yAt(b[i - 1], rightMax)}, pr, rightColour, 2, cv::LINE_AA);
    }
  }
  cv::putText(img, xLabel, {leftPx + pw / 2 - 20, H - 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  // The right label starts 260 px left of the right axis.
  cv::putText(img, left.label, {leftPx, top - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, leftColour, 1,
              cv::LINE_AA);
  cv::putText(img, right.label, {leftPx + pw - 260, top - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              rightColour, 1, cv::LINE_AA);
  world::writeImageFile(img, png);
}

}  // namespace winnav::viz
