#include "winnav/viz/PlanDrawing.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>

#include "Draw.h"
#include "winnav/core/Angles.h"
#include "winnav/core/Error.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/viz/RoomColours.h"

namespace winnav::viz {

using world::Door;
using world::House;
using world::Object;
using world::Rect;
using world::Room;
using world::Stairs;

namespace {

constexpr int32_t kLegendEntryPx = 150;
constexpr int32_t kLegendRowPx = 20;

cv::Point pt(const std::array<double, 2>& p) {
  return cv::Point(static_cast<int>(std::lround(p[0])), static_cast<int>(std::lround(p[1])));
}

int32_t floorOf(const House& house, double z) {
  const int32_t f = static_cast<int32_t>(std::floor(z / house.floorHeightM + 1e-9));
  return std::clamp(f, 0, std::max(0, house.numFloors - 1));
}

// Text centred at `centre`, shrunk to fit `maxWidthPx` down to a minimum scale.
void centredText(cv::Mat& img, const std::string& text, cv::Point centre, double scale,
                 double maxWidthPx, const cv::Scalar& colour, int thickness = 1) {
  int baseline = 0;
  cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
  while (size.width > maxWidthPx && scale > 0.3) {
    scale *= 0.9;
    size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
  }
  cv::putText(img, text, cv::Point(centre.x - size.width / 2, centre.y + size.height / 2),
              cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

std::vector<std::string> roomTypes(const House& house) {
  std::set<std::string> codes;
  for (const Room& r : house.rooms) codes.insert(r.type);
  return {codes.begin(), codes.end()};
}

// Wall segments of one room side with the door openings on it cut out.
std::vector<std::pair<double, double>> wallPieces(double a0, double a1,
                                                  std::vector<std::pair<double, double>> gaps) {
  std::sort(gaps.begin(), gaps.end());
  std::vector<std::pair<double, double>> pieces;
  double at = a0;
  for (const auto& [g0, g1] : gaps) {
    if (g0 > at) pieces.emplace_back(at, std::min(g0, a1));
    at = std::max(at, g1);
  }
  if (at < a1) pieces.emplace_back(at, a1);
  return pieces;
}

void drawDoorSwing(cv::Mat& img, const PlanLayout& L, const House& house, const Door& d) {
  const int32_t into = d.roomA >= 0 ? d.roomA : d.roomB;
  if (into < 0) return;
  const Rect& r = house.rooms[static_cast<size_t>(into)].rect;
  // Unit normal (world) from the door into room `into`.
  double nx = 0, ny = 0;
  if (d.vertical())
    nx = r.centerX() < d.x0 ? -1 : 1;
  else
    ny = r.centerY() < d.y0 ? -1 : 1;
  const double w = d.widthM();
  const auto hinge = L.toPixel(d.floor, d.x0, d.y0);
  const auto closed = L.toPixel(d.floor, d.x1, d.y1);
  const auto open = L.toPixel(d.floor, d.x0 + nx * w, d.y0 + ny * w);
  const cv::Scalar colour = rgb(120, 110, 100);
  cv::line(img, pt(hinge), pt(open), colour, 1, cv::LINE_AA);
  double a1 = std::atan2(closed[1] - hinge[1], closed[0] - hinge[0]) * 180 / kPi;
  double a2 = std::atan2(open[1] - hinge[1], open[0] - hinge[0]) * 180 / kPi;
  if (a2 - a1 > 180) a2 -= 360;
  if (a1 - a2 > 180) a2 += 360;
  const int radius = static_cast<int>(std::lround(w * L.pixelsPerMetre));
  cv::ellipse(img, pt(hinge), cv::Size(radius, radius), 0, std::min(a1, a2), std::max(a1, a2),
              colour, 1, cv::LINE_AA);
}

void drawDashed(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const int n = std::max(1, static_cast<int>(len / 6));
  for (int i = 0; i < n; i += 2) {
    const double t0 = static_cast<double>(i) / n, t1 = std::min(1.0, (i + 1.0) / n);
    cv::line(img, a + (b - a) * t0, a + (b - a) * t1, colour, thickness, cv::LINE_AA);
  }
}

}  // namespace

std::array<double, 2> PlanLayout::toPixel(int32_t floor, double x, double y) const {
  return {floor * panelWidthPx + marginPx + (x - minX) * pixelsPerMetre,
          titleHeightPx + marginPx + (maxY - y) * pixelsPerMetre};
}

PlanLayout planLayout(const House& house, int32_t pixelsPerMetre) {
  WINNAV_CHECK(!house.rooms.empty(), "drawPlan: house '", house.scan, "' has no rooms");
  WINNAV_CHECK(pixelsPerMetre >= 4 && pixelsPerMetre <= 1000,
               "drawPlan: pixelsPerMetre must be 4..1000, got ", pixelsPerMetre);
  PlanLayout L;
  L.pixelsPerMetre = pixelsPerMetre;
  L.minX = L.maxX = house.rooms[0].rect.x0;
  L.minY = L.maxY = house.rooms[0].rect.y0;
  for (const Room& r : house.rooms) {
    L.minX = std::min(L.minX, r.rect.x0);
    L.minY = std::min(L.minY, r.rect.y0);
    L.maxX = std::max(L.maxX, r.rect.x1);
    L.maxY = std::max(L.maxY, r.rect.y1);
  }
  L.panelWidthPx =
      static_cast<int32_t>(std::ceil((L.maxX - L.minX) * pixelsPerMetre - 1e-9)) + 2 * L.marginPx;
  L.panelHeightPx =
      static_cast<int32_t>(std::ceil((L.maxY - L.minY) * pixelsPerMetre - 1e-9)) + 2 * L.marginPx;
  L.widthPx = std::max(1, house.numFloors) * L.panelWidthPx;
  const int32_t numTypes = static_cast<int32_t>(roomTypes(house).size());
  const int32_t perRow = std::max(1, L.widthPx / kLegendEntryPx);
  const int32_t rows = (numTypes + perRow - 1) / perRow;
  L.legendHeightPx = 12 + rows * kLegendRowPx;
  L.heightPx = L.titleHeightPx + L.panelHeightPx + L.legendHeightPx;
  return L;
}

void drawPlan(const House& house, const PlanOverlay& overlay, const std::filesystem::path& pngFile,
              int32_t pixelsPerMetre) {
  const PlanLayout L = planLayout(house, pixelsPerMetre);
  const std::string file = pngFile.string();
  const int32_t numPoints = static_cast<int32_t>(overlay.viewpoints.size());
  for (size_t i = 0; i < overlay.edges.size(); ++i) {
    const auto [a, b] = overlay.edges[i];
    WINNAV_CHECK(a >= 0 && a < numPoints && b >= 0 && b < numPoints, file, ": overlay edge ", i,
                 " (", a, ", ", b, ") is out of range for ", numPoints, " viewpoints");
  }
  for (const auto* path : {&overlay.path, &overlay.referencePath}) {
    for (size_t i = 0; i < path->size(); ++i) {
      WINNAV_CHECK((*path)[i] >= 0 && (*path)[i] < numPoints, file, ": overlay path step ", i, " (", (*path)[i],
                   ") is out of range for ", numPoints, " viewpoints");
    }
  }

  cv::Mat img(L.heightPx, L.widthPx, CV_8UC3, rgb(250, 250, 248));
  const double ppm = pixelsPerMetre;
  const double textScale = std::clamp(0.45 * ppm / 40.0, 0.32, 0.8);
  const int wallPx = std::max(2, static_cast<int>(std::lround(ppm / 14.0)));
  const cv::Scalar wallColour = rgb(45, 42, 40);
  auto rectPx = [&](int32_t floor, double x0, double y0, double x1, double y1) {
    const cv::Point a = pt(L.toPixel(floor, x0, y1)), b = pt(L.toPixel(floor, x1, y0));
    return cv::Rect(a, b);
  };

  // Panels: background and floor captions.
  for (int32_t f = 0; f < house.numFloors; ++f) {
    const cv::Rect panel(f * L.panelWidthPx, L.titleHeightPx, L.panelWidthPx, L.panelHeightPx);
    cv::rectangle(img, panel, rgb(238, 238, 234), cv::FILLED);
    cv::rectangle(img, panel, rgb(200, 200, 195), 1);
    cv::putText(img, "floor " + std::to_string(f),
                cv::Point(panel.x + 8, panel.y + std::min(20, L.marginPx - 6)),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, rgb(90, 90, 90), 1, cv::LINE_AA);
  }
  // Room fills.
  for (const Room& r : house.rooms) {
    cv::rectangle(img, rectPx(r.floor, r.rect.x0, r.rect.y0, r.rect.x1, r.rect.y1),
                  bgr(planRoomColour(r.type)), cv::FILLED);
  }
  // Stairs: one hatch line per step and an arrow up the flight, on both floors.
  for (const Stairs& s : house.stairs) {
    for (int32_t room : {s.lowerRoom, s.upperRoom}) {
      if (room < 0 || static_cast<size_t>(room) >= house.rooms.size()) continue;
      const int32_t f = house.rooms[static_cast<size_t>(room)].floor;
      const Rect& q = s.rect;
      cv::rectangle(img, rectPx(f, q.x0, q.y0, q.x1, q.y1), rgb(225, 215, 195), cv::FILLED);
      const int32_t steps =
          std::max(2, static_cast<int32_t>(std::lround(house.floorHeightM / 0.18)));
      for (int32_t k = 0; k <= steps; ++k) {
        const double t = static_cast<double>(k) / steps;
        std::array<double, 2> a, b;
        if (s.ascendsAlongX) {
          const double x = q.x0 + t * q.width();
          a = L.toPixel(f, x, q.y0);
          b = L.toPixel(f, x, q.y1);
        } else {
          const double y = q.y0 + t * q.depth();
          a = L.toPixel(f, q.x0, y);
          b = L.toPixel(f, q.x1, y);
        }
        cv::line(img, pt(a), pt(b), rgb(140, 125, 100), 1, cv::LINE_AA);
      }
      const auto from = s.ascendsAlongX ? L.toPixel(f, q.x0 + 0.1 * q.width(), q.centerY())
                                        : L.toPixel(f, q.centerX(), q.y0 + 0.1 * q.depth());
      const auto to = s.ascendsAlongX ? L.toPixel(f, q.x1 - 0.1 * q.width(), q.centerY())
                                      : L.toPixel(f, q.centerX(), q.y1 - 0.1 * q.depth());
      cv::arrowedLine(img, pt(from), pt(to), rgb(90, 70, 40), 2, cv::LINE_AA, 0, 0.15);
      const auto mid = L.toPixel(f, q.centerX(), q.centerY());
      centredText(img, room == s.lowerRoom ? "up" : "down", pt(mid) + cv::Point(0, 14),
                  textScale * 0.8, q.width() * ppm, rgb(90, 70, 40));
    }
  }
  // Furniture: boxes tinted with their colour, outlined, labelled by category.
  for (const Object& o : house.objects) {
    if (o.room < 0 || static_cast<size_t>(o.room) >= house.rooms.size()) continue;
    const int32_t f = house.rooms[static_cast<size_t>(o.room)].floor;
    const cv::Rect box = rectPx(f, o.footprint.x0, o.footprint.y0, o.footprint.x1, o.footprint.y1);
    const cv::Scalar fill =
        rgb((o.colour[0] + 2 * 235) / 3, (o.colour[1] + 2 * 235) / 3, (o.colour[2] + 2 * 235) / 3);
    cv::rectangle(img, box, fill, cv::FILLED);
    cv::rectangle(img, box, o.blocksWalking ? rgb(80, 70, 60) : rgb(130, 130, 160), 1, cv::LINE_AA);
    const cv::Point c(box.x + box.width / 2, box.y + box.height / 2);
    centredText(img, o.category, c, textScale * 0.7, std::max(box.width, 40), rgb(70, 60, 50));
  }
  // Walls with gaps at doors, then door swings.
  for (const Room& r : house.rooms) {
    std::vector<std::pair<double, double>> gaps[4];  // west, east, south, north
    for (const Door& d : house.doors) {
      if (d.roomA != r.id && d.roomB != r.id) continue;
      if (d.vertical()) {
        const int side = std::abs(d.x0 - r.rect.x0) < 1e-6   ? 0
                         : std::abs(d.x0 - r.rect.x1) < 1e-6 ? 1
                                                             : -1;
        if (side >= 0) gaps[side].emplace_back(std::min(d.y0, d.y1), std::max(d.y0, d.y1));
      } else {
        const int side = std::abs(d.y0 - r.rect.y0) < 1e-6   ? 2
                         : std::abs(d.y0 - r.rect.y1) < 1e-6 ? 3
                                                             : -1;
        if (side >= 0) gaps[side].emplace_back(std::min(d.x0, d.x1), std::max(d.x0, d.x1));
      }
    }
    const Rect& q = r.rect;
    for (int side = 0; side < 4; ++side) {
      const bool vertical = side < 2;
      const double fixed = side == 0 ? q.x0 : side == 1 ? q.x1 : side == 2 ? q.y0 : q.y1;
      const auto pieces =
          vertical ? wallPieces(q.y0, q.y1, gaps[side]) : wallPieces(q.x0, q.x1, gaps[side]);
      for (const auto& [a0, a1] : pieces) {
        const auto p0 = vertical ? L.toPixel(r.floor, fixed, a0) : L.toPixel(r.floor, a0, fixed);
        const auto p1 = vertical ? L.toPixel(r.floor, fixed, a1) : L.toPixel(r.floor, a1, fixed);
        cv::line(img, pt(p0), pt(p1), wallColour, wallPx, cv::LINE_8);
      }
    }
  }
  for (const Door& d : house.doors) drawDoorSwing(img, L, house, d);
  // Room labels (after walls so they stay readable).
  for (const Room& r : house.rooms) {
    const auto c = L.toPixel(r.floor, r.rect.centerX(), r.rect.centerY());
    const std::string label = roomTypeName(r.type);
    centredText(img, label, pt(c) - cv::Point(0, 8), textScale, r.rect.width() * ppm - 6,
                rgb(30, 30, 30), 1);
    centredText(img, "#" + std::to_string(r.id), pt(c) + cv::Point(0, 8), textScale * 0.7,
                r.rect.width() * ppm - 6, rgb(100, 100, 100), 1);
  }
  // Overlay: edges, viewpoints, path.
  std::vector<int32_t> floorOfPoint(static_cast<size_t>(numPoints));
  std::vector<std::array<double, 2>> pxPoint(static_cast<size_t>(numPoints));
  for (int32_t i = 0; i < numPoints; ++i) {
    const auto& v = overlay.viewpoints[static_cast<size_t>(i)];
    floorOfPoint[static_cast<size_t>(i)] = floorOf(house, v[2]);
    pxPoint[static_cast<size_t>(i)] = {v[0], v[1]};
  }
  auto px = [&](int32_t i, int32_t f) {
    return pt(L.toPixel(f, pxPoint[static_cast<size_t>(i)][0], pxPoint[static_cast<size_t>(i)][1]));
  };
  const cv::Scalar edgeColour = rgb(70, 110, 190);
  for (const auto& [a, b] : overlay.edges) {
    const int32_t fa = floorOfPoint[static_cast<size_t>(a)],
                  fb = floorOfPoint[static_cast<size_t>(b)];
    if (fa == fb) {
      cv::line(img, px(a, fa), px(b, fa), edgeColour, 1, cv::LINE_AA);
    } else {
      drawDashed(img, px(a, fa), px(b, fa), edgeColour, 1);
      drawDashed(img, px(a, fb), px(b, fb), edgeColour, 1);
    }
  }
  const int dot = std::max(2, static_cast<int>(std::lround(ppm / 13.0)));
  for (int32_t i = 0; i < numPoints; ++i) {
    const cv::Point p = px(i, floorOfPoint[static_cast<size_t>(i)]);
    cv::circle(img, p, dot, rgb(40, 80, 170), cv::FILLED, cv::LINE_AA);
    cv::circle(img, p, dot, rgb(255, 255, 255), 1, cv::LINE_AA);
  }
  const int thick = std::max(3, static_cast<int>(std::lround(ppm / 10.0)));
  auto polyline = [&](const std::vector<int32_t>& path, const cv::Scalar& colour, int width) {
    for (size_t k = 1; k < path.size(); ++k) {
      const int32_t a = path[k - 1], b = path[k];
      const int32_t fa = floorOfPoint[static_cast<size_t>(a)], fb = floorOfPoint[static_cast<size_t>(b)];
      cv::line(img, px(a, fa), px(b, fa), colour, width, cv::LINE_AA);
      if (fb != fa) cv::line(img, px(a, fb), px(b, fb), colour, width, cv::LINE_AA);
    }
  };
  polyline(overlay.referencePath, rgb(120, 175, 240), thick * 2 + 2);
  if (!overlay.path.empty()) {
    polyline(overlay.path, rgb(235, 110, 20), thick);
    const int32_t first = overlay.path.front(), last = overlay.path.back();
    const int marker = dot * 2 + 2;
    const cv::Point s = px(first, floorOfPoint[static_cast<size_t>(first)]);
    cv::circle(img, s, marker, rgb(30, 170, 60), cv::FILLED, cv::LINE_AA);
    cv::circle(img, s, marker, rgb(255, 255, 255), 2, cv::LINE_AA);
    centredText(img, "S", s, 0.4, 40, rgb(255, 255, 255), 1);
    const cv::Point e = px(last, floorOfPoint[static_cast<size_t>(last)]);
    cv::rectangle(img, cv::Rect(e.x - marker, e.y - marker, 2 * marker, 2 * marker),
                  rgb(210, 40, 40), cv::FILLED, cv::LINE_AA);
    cv::rectangle(img, cv::Rect(e.x - marker, e.y - marker, 2 * marker, 2 * marker),
                  rgb(255, 255, 255), 2, cv::LINE_AA);
    centredText(img, "E", e, 0.4, 40, rgb(255, 255, 255), 1);
  }
  // Title bar.
  cv::rectangle(img, cv::Rect(0, 0, L.widthPx, L.titleHeightPx), rgb(60, 70, 90), cv::FILLED);
  const std::string title = "scan " + house.scan + "   " + std::to_string(house.numFloors) +
                            (house.numFloors == 1 ? " floor, " : " floors, ") +
                            std::to_string(house.rooms.size()) + " rooms";
  cv::putText(img, title, cv::Point(10, 26), cv::FONT_HERSHEY_SIMPLEX, 0.6, rgb(255, 255, 255), 1,
              cv::LINE_AA);
  // Scale bar in the first panel's bottom margin: the longest of 1, 2, 5, 10, 20 m that fits
  // in 150 px (at least 1 m).
  {
    int32_t metres = 1;
    for (const int32_t m : {2, 5, 10, 20}) {
      if (m * L.pixelsPerMetre <= 150) metres = m;
    }
    const int32_t barPx = metres * L.pixelsPerMetre;
    const int32_t y = L.titleHeightPx + L.panelHeightPx - 12, x0 = 10;
    const cv::Scalar ink = rgb(40, 40, 40);
    cv::line(img, cv::Point(x0, y), cv::Point(x0 + barPx, y), ink, 2);
    for (const int32_t x : {x0, x0 + barPx}) cv::line(img, cv::Point(x, y - 5), cv::Point(x, y + 5), ink, 2);
    cv::putText(img, std::to_string(metres) + " m", cv::Point(x0 + barPx + 6, y + 5), cv::FONT_HERSHEY_SIMPLEX,
                0.42, ink, 1, cv::LINE_AA);
  }
  // Legend of the room types present.
  const auto types = roomTypes(house);
  const int32_t perRow = std::max(1, L.widthPx / kLegendEntryPx);
  const int32_t legendTop = L.titleHeightPx + L.panelHeightPx;
  for (size_t k = 0; k < types.size(); ++k) {
    const int32_t row = static_cast<int32_t>(k) / perRow, col = static_cast<int32_t>(k) % perRow;
    const int32_t x = 10 + col * kLegendEntryPx, y = legendTop + 8 + row * kLegendRowPx;
    cv::rectangle(img, cv::Rect(x, y, 14, 14), bgr(planRoomColour(types[k])), cv::FILLED);
    cv::rectangle(img, cv::Rect(x, y, 14, 14), wallColour, 1);
    cv::putText(img, roomTypeName(types[k]), cv::Point(x + 20, y + 12), cv::FONT_HERSHEY_SIMPLEX,
                0.42, rgb(40, 40, 40), 1, cv::LINE_AA);
  }

  world::writeImageFile(img, pngFile);
}

}  // namespace winnav::viz
