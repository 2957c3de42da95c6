#include "winnav/viz/LocalityMapDrawing.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "Draw.h"
#include "winnav/core/Error.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/viz/RoomColours.h"

namespace winnav::viz {

using knowledge::kCellNone;
using knowledge::kCellUnknown;

std::string headingCaption(double radians) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "heading %.2f rad", radians);
  return buf;
}

void drawLocalityMap(const std::vector<int8_t>& cells, const knowledge::LocalityMapConfig& config,
                     const std::string& title, const std::filesystem::path& png,
                     const std::filesystem::path& planPng) {
  const int32_t g = config.grid;
  WINNAV_CHECK(cells.size() == static_cast<size_t>(g) * g, "locality map: expected ", g * g,
               " cells, got ", cells.size());
  const int cell = std::max(24, 360 / g);
  const int gridPx = cell * g;
  const int legendW = 220, top = 40;
  cv::Mat img(top + gridPx + 30, gridPx + legendW + 40, CV_8UC3, cv::Scalar(250, 250, 248));
  auto colourOf = [](int8_t t) { return bgr(localityCellColour(t)); };
  cv::putText(img, title, {10, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(30, 30, 30), 1,
              cv::LINE_AA);
  std::vector<int8_t> present;
  for (int32_t r = 0; r < g; ++r) {
    for (int32_t c = 0; c < g; ++c) {
      const int8_t t = cells[static_cast<size_t>(r) * g + c];
      const cv::Rect box(20 + c * cell, top + r * cell, cell, cell);
      cv::rectangle(img, box, colourOf(t), cv::FILLED);
      cv::rectangle(img, box, cv::Scalar(255, 255, 255), 1);
      if (std::find(present.begin(), present.end(), t) == present.end()) present.push_back(t);
    }
  }
  // The agent: a triangle pointing up in the centre cell.
  const cv::Point centre(20 + (g / 2) * cell + cell / 2, top + (g / 2) * cell + cell / 2);
  std::vector<cv::Point> arrow{{centre.x, centre.y - cell / 3},
                               {centre.x - cell / 4, centre.y + cell / 4},
                               {centre.x + cell / 4, centre.y + cell / 4}};
  cv::fillConvexPoly(img, arrow, cv::Scalar(20, 20, 200), cv::LINE_AA);
  std::sort(present.begin(), present.end());
  int y = top + 10;
  for (const int8_t t : present) {
    cv::rectangle(img, cv::Rect(gridPx + 40, y, 16, 16), colourOf(t), cv::FILLED);
    const std::string name = t == kCellNone      ? "none (wall/outside)"
                             : t == kCellUnknown ? "unknown"
                                                 : roomTypeNameAt(t);
    cv::putText(img, name, {gridPx + 62, y + 13}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    y += 24;
  }
  cv::putText(
      img,
      "agent at the centre, facing up; cell " + std::to_string(config.cellM).substr(0, 4) + " m",
      {10, top + gridPx + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(80, 80, 80), 1,
      cv::LINE_AA);
  cv::Mat out = img;
  if (!planPng.empty()) {
    const cv::Mat plan = world::readPngBgr(planPng);
    const int h = std::max(plan.rows, img.rows);
    cv::Mat left(h, plan.cols, CV_8UC3, cv::Scalar(250, 250, 248)),
        right(h, img.cols, CV_8UC3, cv::Scalar(250, 250, 248));
    plan.copyTo(left(cv::Rect(0, 0, plan.cols, plan.rows)));
    img.copyTo(right(cv::Rect(0, 0, img.cols, img.rows)));
    cv::hconcat(left, right, out);
  }
  world::writeImageFile(out, png);
}

}  // namespace winnav::viz
