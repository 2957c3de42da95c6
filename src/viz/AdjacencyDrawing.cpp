#include "winnav/viz/AdjacencyDrawing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "Draw.h"
#include "winnav/core/Error.h"
#include "winnav/core/RoomTypes.h"

namespace winnav::viz {

namespace {

using knowledge::AdjacencyKind;
using knowledge::adjacencyKindName;
using knowledge::AdjacencyMatrices;
using knowledge::conditionalMatrix;

constexpr size_t kCells = static_cast<size_t>(kNumRoomTypes) * kNumRoomTypes;

constexpr int kCellPx = 18;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kLabelScale = 0.42;
constexpr double kHeadScale = 0.55;
constexpr double kTitleScale = 0.7;
const cv::Scalar kInk(30, 30, 30);
const cv::Scalar kEmpty(225, 225, 225);
constexpr int kGapPx = 36;
constexpr int kBarPx = 22;

int textWidth(const std::string& s, double scale, int thick = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thick, &base).width;
}

std::vector<cv::Vec3b> viridis() {
  cv::Mat ramp(256, 1, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(i, 0) = static_cast<uint8_t>(i);
  cv::Mat colour;
  cv::applyColorMap(ramp, colour, cv::COLORMAP_VIRIDIS);
  std::vector<cv::Vec3b> lut(256);
  for (int i = 0; i < 256; ++i) lut[i] = colour.at<cv::Vec3b>(i, 0);
  return lut;
}

cv::Scalar colourOf(const std::vector<cv::Vec3b>& lut, double v, double vmax) {
  const int k = static_cast<int>(std::lround(std::clamp(v / vmax, 0.0, 1.0) * 255.0));
  return cv::Scalar(lut[k][0], lut[k][1], lut[k][2]);
}

/// One data set's view of the types to draw.
struct PanelData {
  std::vector<double> p;       // [30·30] conditional
  std::vector<int64_t> count;  // [30·30] pair counts
  int64_t pairs = 0;           // unordered pairs with the flag
};

PanelData panelData(const AdjacencyMatrices& m, AdjacencyKind kind) {
  PanelData d;
  d.p = conditionalMatrix(m, kind);
  d.count = m.matrix(kind);
  for (int32_t i = 0; i < kNumRoomTypes; ++i) {
    for (int32_t j = i; j < kNumRoomTypes; ++j) d.pairs += d.count[i * kNumRoomTypes + j];
  }
  return d;
}

/// Geometry shared by all panels of one picture.
struct Layout {
  std::vector<int32_t> order;  // type indices, top to bottom / left to right
  int labelW = 0;              // widest row label, px
  int colLabelH = 0;           // widest column label (drawn rotated), px
  int grid() const { return static_cast<int>(order.size()) * kCellPx; }
  int panelW() const { return labelW + 6 + grid(); }
  int panelH() const { return 24 + colLabelH + 6 + grid(); }
};

std::string rowLabel(const AdjacencyMatrices& m, int32_t t) {
  return roomTypeName(m.codes[t]) + " (" + std::to_string(m.rooms[t]) + ")";
}

/// Draws one panel with its top-left corner at (x, y): heading, rotated column labels,
/// row labels ("name (rooms)") and the cells.
void drawPanel(cv::Mat& img, int x, int y, const Layout& lay, const AdjacencyMatrices& m,
               const PanelData& d, const std::string& heading, double vmax,
               const std::vector<cv::Vec3b>& lut) {
  const int gx = x + lay.labelW + 6, gy = y + 24 + lay.colLabelH + 6;
  cv::putText(img, heading, {gx, y + 17}, kFont, kHeadScale, kInk, 1, cv::LINE_AA);
  // Column labels: written horizontally into a strip, then rotated a quarter turn
  // anticlockwise so that they read upwards and start next to the grid.
  const int n = static_cast<int>(lay.order.size());
  cv::Mat strip(n * kCellPx, lay.colLabelH, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int k = 0; k < n; ++k) {
    cv::putText(strip, roomTypeName(m.codes[lay.order[k]]), {2, k * kCellPx + kCellPx - 5}, kFont,
                kLabelScale, kInk, 1, cv::LINE_AA);
  }
  cv::Mat rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  rotated.copyTo(img(cv::Rect(gx, y + 24, rotated.cols, rotated.rows)));
  for (int r = 0; r < n; ++r) {
    const int32_t ti = lay.order[r];
    const std::string label = rowLabel(m, ti);
    cv::putText(img, label,
                {gx - 6 - textWidth(label, kLabelScale), gy + r * kCellPx + kCellPx - 5}, kFont,
                kLabelScale, kInk, 1, cv::LINE_AA);
    for (int c = 0; c < n; ++c) {
      const int32_t tj = lay.order[c];
      const size_t at = static_cast<size_t>(ti) * kNumRoomTypes + tj;
      const cv::Scalar colour = d.count[at] == 0 ? kEmpty : colourOf(lut, d.p[at], vmax);
      cv::rectangle(img, cv::Rect(gx + c * kCellPx, gy + r * kCellPx, kCellPx - 1, kCellPx - 1),
                    colour, cv::FILLED);
    }
  }
}

/// Vertical colour bar at (x, y) of height h with five labelled ticks and an "no pairs" swatch.
void drawColourBar(cv::Mat& img, int x, int y, int h, double vmax, bool saturated,
                   const std::vector<cv::Vec3b>& lut) {
  cv::putText(img, "P(nbr | room)", {x - 10, y - 10}, kFont, kLabelScale, kInk, 1, cv::LINE_AA);
  for (int k = 0; k < h; ++k) {
    const double v = vmax * (1.0 - static_cast<double>(k) / (h - 1));
    cv::line(img, {x, y + k}, {x + kBarPx, y + k}, colourOf(lut, v, vmax));
  }
  cv::rectangle(img, cv::Rect(x, y, kBarPx, h), kInk, 1);
  for (int t = 0; t <= 4; ++t) {
    const double v = vmax * t / 4.0;
    const int ty = y + h - 1 - static_cast<int>(std::lround((h - 1) * t / 4.0));
    cv::line(img, {x + kBarPx, ty}, {x + kBarPx + 4, ty}, kInk);
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%s%.2f", (t == 4 && saturated) ? ">=" : "", v);
    cv::putText(img, buf, {x + kBarPx + 7, ty + 5}, kFont, kLabelScale, kInk, 1, cv::LINE_AA);
  }
  cv::rectangle(img, cv::Rect(x, y + h + 14, kBarPx, kCellPx - 1), kEmpty, cv::FILLED);
  cv::putText(img, "no pairs", {x + kBarPx + 7, y + h + 14 + kCellPx - 5}, kFont, kLabelScale, kInk,
              1, cv::LINE_AA);
}

constexpr int kBarBlockW = 130;  // colour bar, ticks and their labels

/// Top of the colour scale: the 98th percentile of the non-zero cells drawn (a few rare
/// types with a single neighbour would otherwise hold P = 1 and wash out the rest), rounded
/// up to 0.05. `saturated` says whether some cell lies above it.
double colourScaleMax(const std::vector<const PanelData*>& panels,
                      const std::vector<int32_t>& order, bool& saturated) {
  std::vector<double> values;
  for (const PanelData* d : panels) {
    for (int32_t i : order) {
      for (int32_t j : order) {
        const size_t at = static_cast<size_t>(i) * kNumRoomTypes + j;
        if (d->count[at] > 0) values.push_back(d->p[at]);
      }
    }
  }
  if (values.empty()) {
    saturated = false;
    return 1.0;
  }
  std::sort(values.begin(), values.end());
  const double q =
      values[static_cast<size_t>(std::floor(0.98 * static_cast<double>(values.size() - 1)))];
  const double vmax = std::min(1.0, std::max(0.05, std::ceil(q / 0.05 - 1e-9) * 0.05));
  saturated = values.back() > vmax + 1e-12;
  return vmax;
}

Layout makeLayout(const std::vector<int32_t>& order,
                  const std::vector<const AdjacencyMatrices*>& sets) {
  Layout lay;
  lay.order = order;
  for (int32_t t : order) {
    for (const AdjacencyMatrices* m : sets)
      lay.labelW = std::max(lay.labelW, textWidth(rowLabel(*m, t), kLabelScale));
    lay.colLabelH =
        std::max(lay.colLabelH, textWidth(roomTypeName(sets.front()->codes[t]), kLabelScale) + 6);
  }
  return lay;
}

void checkMatrices(const AdjacencyMatrices& m, const std::string& what) {
  WINNAV_CHECK(m.codes.size() == static_cast<size_t>(kNumRoomTypes) &&
                   m.rooms.size() == m.codes.size() && m.connected.size() == kCells &&
                   m.navigable.size() == kCells && m.visible.size() == kCells,
               what, ": adjacency matrices have the wrong size");
}

// The heat maps create the folder they are written into.
void writeHeatmapPng(const cv::Mat& img, const std::filesystem::path& png) {
  if (png.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(png.parent_path(), ec);
  }
  world::writeImageFile(img, png);
}

std::vector<int32_t> presentTypesByFrequency(const std::vector<double>& weight) {
  std::vector<int32_t> order;
  for (int32_t t = 0; t < kNumRoomTypes; ++t) {
    if (weight[t] > 0) order.push_back(t);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int32_t a, int32_t b) { return weight[a] > weight[b]; });
  return order;
}

}  // namespace

void drawAdjacencyHeatmap(const AdjacencyMatrices& m, const std::string& title,
                          const std::filesystem::path& png,
                          const std::vector<AdjacencyKind>& kinds) {
  checkMatrices(m, png.string());
  WINNAV_CHECK(!kinds.empty(), png.string(), ": no matrix chosen");
  std::vector<double> weight(kNumRoomTypes, 0.0);
  for (int32_t t = 0; t < kNumRoomTypes; ++t) weight[t] = static_cast<double>(m.rooms[t]);
  const Layout lay = makeLayout(presentTypesByFrequency(weight), {&m});
  std::vector<PanelData> data;
  for (AdjacencyKind k : kinds) data.push_back(panelData(m, k));
  std::vector<const PanelData*> ptrs;
  for (const PanelData& d : data) ptrs.push_back(&d);
  bool saturated = false;
  const double vmax = colourScaleMax(ptrs, lay.order, saturated);

  const int top = 62;
  const int width = 20 + static_cast<int>(kinds.size()) * (lay.panelW() + kGapPx) + kBarBlockW;
  const int height = top + lay.panelH() + 50;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, title, {20, 28}, kFont, kTitleScale, kInk, 2, cv::LINE_AA);
  cv::putText(img,
              "rows: room type (rooms); columns: neighbour type; colour: P(neighbour type | room "
              "type), each row "
              "normalised; " +
                  std::to_string(m.numScans) + " scans",
              {20, 50}, kFont, kLabelScale + 0.03, kInk, 1, cv::LINE_AA);
  const std::vector<cv::Vec3b> lut = viridis();
  int x = 20;
  for (size_t k = 0; k < kinds.size(); ++k) {
    const std::string heading = std::string(adjacencyKindName(kinds[k])) + "  (" +
                                std::to_string(data[k].pairs) + " room pairs)";
    drawPanel(img, x, top, lay, m, data[k], heading, vmax, lut);
    x += lay.panelW() + kGapPx;
  }
  drawColourBar(img, x, top + 24 + lay.colLabelH + 6, std::max(lay.grid(), 120), vmax, saturated,
                lut);
  writeHeatmapPng(img, png);
}

void drawAdjacencyComparison(const AdjacencyMatrices& a, const std::string& nameA,
                             const AdjacencyMatrices& b, const std::string& nameB,
                             const std::filesystem::path& png,
                             const std::vector<AdjacencyKind>& kinds) {
  checkMatrices(a, png.string() + ": " + nameA);
  checkMatrices(b, png.string() + ": " + nameB);
  WINNAV_CHECK(!kinds.empty(), png.string(), ": no matrix chosen");
  // Order by the mean share of rooms, so that neither data set's size dominates.
  double totalA = 0, totalB = 0;
  for (int32_t t = 0; t < kNumRoomTypes; ++t) {
    totalA += static_cast<double>(a.rooms[t]);
    totalB += static_cast<double>(b.rooms[t]);
  }
  std::vector<double> weight(kNumRoomTypes, 0.0);
  for (int32_t t = 0; t < kNumRoomTypes; ++t) {
    weight[t] = (totalA > 0 ? static_cast<double>(a.rooms[t]) / totalA : 0.0) +
                (totalB > 0 ? static_cast<double>(b.rooms[t]) / totalB : 0.0);
  }
  const Layout lay = makeLayout(presentTypesByFrequency(weight), {&a, &b});
  std::vector<PanelData> da, db;
  std::vector<const PanelData*> ptrs;
  for (AdjacencyKind k : kinds) da.push_back(panelData(a, k)), db.push_back(panelData(b, k));
  for (size_t k = 0; k < kinds.size(); ++k) ptrs.push_back(&da[k]), ptrs.push_back(&db[k]);
  bool saturated = false;
  const double vmax = colourScaleMax(ptrs, lay.order, saturated);

  const int top = 62;
  const int width = 20 + 2 * (lay.panelW() + kGapPx) + kBarBlockW;
  const int height = top + static_cast<int>(kinds.size()) * (lay.panelH() + 24) + 40;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, "Room adjacency: " + nameA + " vs " + nameB, {20, 28}, kFont, kTitleScale, kInk,
              2, cv::LINE_AA);
  cv::putText(img,
              "same type order and colour scale; rows: room type (rooms); colour: P(neighbour type "
              "| room type), "
              "each row normalised",
              {20, 50}, kFont, kLabelScale + 0.03, kInk, 1, cv::LINE_AA);
  const std::vector<cv::Vec3b> lut = viridis();
  int y = top;
  for (size_t k = 0; k < kinds.size(); ++k) {
    const std::string kind = adjacencyKindName(kinds[k]);
    drawPanel(img, 20, y, lay, a, da[k],
              nameA + ": " + kind + " (" + std::to_string(da[k].pairs) + " pairs, " +
                  std::to_string(a.numScans) + " scans)",
              vmax, lut);
    drawPanel(img, 20 + lay.panelW() + kGapPx, y, lay, b, db[k],
              nameB + ": " + kind + " (" + std::to_string(db[k].pairs) + " pairs, " +
                  std::to_string(b.numScans) + " scans)",
              vmax, lut);
    y += lay.panelH() + 24;
  }
  drawColourBar(img, 20 + 2 * (lay.panelW() + kGapPx), top + 24 + lay.colLabelH + 6,
                std::max(lay.grid(), 120), vmax, saturated, lut);
  writeHeatmapPng(img, png);
}

}  // namespace winnav::viz
