// Renderer and plan drawing on small hand-built houses: analytic depths (walls, through a door,
// floor at −30°, the upper floor outside and inside a stairwell), ORB keypoints on a furnished
// room, determinism across thread counts, PNG writers and the plan's size.
//
// Set WINNAV_RENDER_DEBUG_DIR to a folder to also get the rendered views, panoramas and plans
// there for a look.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "HouseFixtures.h"
#include "winnav/core/Error.h"
#include "winnav/viz/PlanDrawing.h"
#include "winnav/world/Camera.h"
#include "winnav/world/Renderer.h"

namespace winnav::world {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

using test::fixtureBox;

// The shared two-room house; the camera stands at (2, 3) in the bedroom, 1.5 m above the floor.
House twoRooms() { return test::twoRoomHouse("test_two_rooms"); }

// Two floors joined by stairs: on each floor a hallway [0,4]×[0,6] and a stair room
// [4,7]×[0,6] whose flight [4.5,6.5]×[1,5] rises towards +y.
House twoFloors() {
  House h;
  h.scan = "test_two_floors";
  h.numFloors = 2;
  for (int32_t f = 0; f < 2; ++f) {
    Room hall;
    hall.id = 2 * f;
    hall.type = "h";
    hall.floor = f;
    hall.rect = {0, 0, 4, 6};
    hall.floorMaterial = Material::kCarpet;
    hall.floorColour = {120, 110, 150};
    Room stairs;
    stairs.id = 2 * f + 1;
    stairs.type = "s";
    stairs.floor = f;
    stairs.rect = {4, 0, 7, 6};
    stairs.floorMaterial = Material::kStone;
    stairs.floorColour = {170, 165, 155};
    h.rooms.push_back(hall);
    h.rooms.push_back(stairs);
    Door d;
    d.id = f;
    d.roomA = 2 * f;
    d.roomB = 2 * f + 1;
    d.floor = f;
    d.x0 = d.x1 = 4;
    d.y0 = 0.3;
    d.y1 = 1.3;
    h.doors.push_back(d);
  }
  Stairs s;
  s.lowerRoom = 1;
  s.upperRoom = 3;
  s.rect = {4.5, 1, 6.5, 5};
  s.ascendsAlongX = false;
  h.stairs = {s};
  return h;
}

float centreDepth(const ViewImage& v) {
  return v.depthM[static_cast<size_t>(v.heightPx / 2) * v.widthPx + v.widthPx / 2];
}

// Depth along the optical axis of the floor point seen by pixel (u, v) from height `h`.
double floorDepth(int32_t viewIndex, double u, double v, double h) {
  ViewCamera cam;
  const double heading = (viewIndex % 12) * kPi / 6, elevation = (viewIndex / 12 - 1) * kPi / 6;
  const auto d = cam.rayDirection(heading, elevation, u, v);
  const double along = h / -d[2];
  const double f[3] = {std::sin(heading) * std::cos(elevation),
                       std::cos(heading) * std::cos(elevation), std::sin(elevation)};
  return along * (d[0] * f[0] + d[1] * f[1] + d[2] * f[2]);
}

int32_t orbKeypoints(const ViewImage& v) {
  cv::Mat rgb(v.heightPx, v.widthPx, CV_8UC3, const_cast<uint8_t*>(v.rgb.data()));
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  auto orb = cv::ORB::create(500, 1.2f, 8, 15, 0, 2, cv::ORB::HARRIS_SCORE, 15, 10);
  std::vector<cv::KeyPoint> keypoints;
  orb->detect(grey, keypoints);
  return static_cast<int32_t>(keypoints.size());
}

fs::path scratchDir() {
  const fs::path dir = fs::temp_directory_path() / "winnav_test_renderer";
  fs::create_directories(dir);
  return dir;
}

// Extra copies for a person to look at, when asked for.
void debugCopy(const std::string& name, const std::function<void(const fs::path&)>& write) {
  if (const char* dir = std::getenv("WINNAV_RENDER_DEBUG_DIR")) {
    fs::create_directories(dir);
    write(fs::path(dir) / name);
  }
}

TEST(Renderer, HorizonCentreDepthIsDistanceToFacedWall) {
  const Renderer r(twoRooms(), RenderConfig{});
  ViewImage v;
  // Camera (2, 3, 1.5): south wall y = 0 at 3 m, west wall x = 0 at 2 m, north wall at 3 m.
  r.renderView(2, 3, 1.5, 18, v);  // heading 180°: −y
  EXPECT_NEAR(centreDepth(v), 3.0, 0.01);
  r.renderView(2, 3, 1.5, 21, v);  // heading 270°: −x
  EXPECT_NEAR(centreDepth(v), 2.0, 0.01);
  r.renderView(2, 3, 1.5, 12, v);  // heading 0°: +y, above the bed and the chest
  EXPECT_NEAR(centreDepth(v), 3.0, 0.01);
  EXPECT_EQ(v.widthPx, 160);
  EXPECT_EQ(v.heightPx, 120);
  EXPECT_EQ(v.rgb.size(), 160u * 120u * 3u);
  EXPECT_EQ(v.depthM.size(), 160u * 120u);
}

TEST(Renderer, DepthThroughOpenDoorReachesNextRoomsFarWall) {
  const Renderer r(twoRooms(), RenderConfig{});
  ViewImage v;
  r.renderView(2, 3, 1.5, 15, v);  // heading 90°: +x through the door at x = 5
  EXPECT_NEAR(centreDepth(v), 7.0, 0.01);
  // Above the door height (2.1 m) the same direction meets the lintel on x = 5.
  r.renderView(2, 3, 2.4, 15, v);
  EXPECT_NEAR(centreDepth(v), 3.0, 0.01);
  // Off the door (y = 1) the wall x = 5 stops the ray.
  r.renderView(2, 1, 1.5, 15, v);
  EXPECT_NEAR(centreDepth(v), 3.0, 0.01);
}

TEST(Renderer, FloorDepthAtMinus30MatchesAnalyticValue) {
  const Renderer r(twoRooms(), RenderConfig{});
  ViewImage v;
  r.renderView(2, 3, 1.5, 6, v);  // heading 180°, elevation −30°: floor at y ≈ 0.4
  const double expected = floorDepth(6, 80.5, 60.5, 1.5);
  EXPECT_NEAR(centreDepth(v), expected, 0.01);
  EXPECT_NEAR(expected, 1.5 / std::sin(kPi / 6), 0.05);  // 3 m along the optical axis
  // The bottom row too (steeper ray).
  EXPECT_NEAR(v.depthM[119 * 160 + 80], floorDepth(6, 80.5, 119.5, 1.5), 0.01);
}

TEST(Renderer, UpperFloorIsSolidExceptOverTheStairwell) {
  const House h = twoFloors();
  const Renderer r(h, RenderConfig{});
  ViewImage v;
  const double z = h.floorZ(1) + h.cameraHeightM;
  // In the upper hallway looking west and down: the floor of floor 1.
  r.renderView(3, 3, z, 9, v);
  EXPECT_NEAR(centreDepth(v), floorDepth(9, 80.5, 60.5, 1.5), 0.01);
  // In the upper stair room above the hole looking down: deeper than the upper floor, at most
  // the lower floor.
  r.renderView(5.5, 1.2, z, 0, v);
  EXPECT_GT(centreDepth(v), floorDepth(0, 80.5, 60.5, 1.5) + 0.1);
  EXPECT_LT(centreDepth(v), floorDepth(0, 80.5, 60.5, 1.5 + h.floorHeightM) + 0.01);
  // From the lower floor the ceiling of the hallway is solid.
  r.renderView(2, 3, 1.5, 24, v);  // heading 0°, elevation +30°
  EXPECT_GT(centreDepth(v), 0.0f);
  EXPECT_LT(centreDepth(v), 2.7f);
}

TEST(Renderer, OutsideDoorShowsSkyAndGround) {
  const Renderer r(twoRooms(), RenderConfig{});
  ViewImage v;
  // From the living room looking south and down out of the outside door at x = 7: the
  // ground (z = 0) beyond the wall y = 0.
  r.renderView(7, 1, 1.5, 6, v);
  EXPECT_NEAR(centreDepth(v), floorDepth(6, 80.5, 60.5, 1.5), 0.01);
  r.renderView(7, 1.5, 1.0, 30, v);  // heading 180°, up 30°
  // Somewhere in the door opening the sky shows: depth 0 there.
  bool sky = false;
  for (float d : v.depthM) sky = sky || d == 0.0f;
  EXPECT_TRUE(sky);
}

TEST(Renderer, FurnishedRoomHasEnoughOrbKeypoints) {
  const Renderer r(twoRooms(), RenderConfig{});
  ViewImage v;
  int32_t minCount = 1 << 30;
  std::string counts;
  for (int32_t k = 0; k < 12; ++k) {
    r.renderView(2, 3, 1.5, 12 + k, v);
    const int32_t n = orbKeypoints(v);
    minCount = std::min(minCount, n);
    counts += std::to_string(n) + " ";
  }
  std::printf("ORB keypoints, horizon views 12..23 of the bedroom: %s\n", counts.c_str());
  // The view facing the bed corner (heading 30°) and every horizon view of the room.
  r.renderView(2, 3, 1.5, 13, v);
  EXPECT_GE(orbKeypoints(v), 100);
  EXPECT_GE(minCount, 100);
}

TEST(Renderer, DeterministicAndIndependentOfThreads) {
  RenderConfig one;
  one.threads = 1;
  RenderConfig two;
  two.threads = 2;
  const House h = twoRooms();
  const auto a = Renderer(h, one).renderPanorama(2, 3, 1.5);
  const auto b = Renderer(h, two).renderPanorama(2, 3, 1.5);
  const auto c = Renderer(h, two).renderPanorama(2, 3, 1.5);
  ASSERT_EQ(a.size(), 36u);
  ASSERT_EQ(b.size(), 36u);
  for (size_t i = 0; i < 36; ++i) {
    EXPECT_EQ(a[i].rgb, b[i].rgb) << "view " << i;
    EXPECT_EQ(a[i].depthM, b[i].depthM) << "view " << i;
    EXPECT_EQ(b[i].rgb, c[i].rgb) << "view " << i;
  }
  // A single view equals the same view of the panorama.
  ViewImage v;
  Renderer(h, one).renderView(2, 3, 1.5, 17, v);
  EXPECT_EQ(v.rgb, a[17].rgb);
}

TEST(Renderer, PanoramaHas36ViewsOfTheConfiguredSize) {
  RenderConfig cfg;
  cfg.widthPx = 64;
  cfg.heightPx = 48;
  const auto views = Renderer(twoRooms(), cfg).renderPanorama(2, 3, 1.5);
  ASSERT_EQ(views.size(), 36u);
  for (const auto& v : views) {
    EXPECT_EQ(v.widthPx, 64);
    EXPECT_EQ(v.heightPx, 48);
    EXPECT_EQ(v.rgb.size(), 64u * 48u * 3u);
  }
}

TEST(Renderer, BadInputThrows) {
  RenderConfig cfg;
  cfg.widthPx = 0;
  EXPECT_THROW(Renderer(twoRooms(), cfg), Error);
  cfg.widthPx = 160;
  cfg.heightPx = -3;
  EXPECT_THROW(cfg.validate(), Error);
  cfg.heightPx = 120;
  cfg.threads = -1;
  EXPECT_THROW(cfg.validate(), Error);
  const Renderer r(twoRooms(), RenderConfig{});
  ViewImage v;
  EXPECT_THROW(r.renderView(2, 3, 1.5, 36, v), Error);
  EXPECT_THROW(r.renderView(2, 3, std::nan(""), 0, v), Error);
  House bad = twoRooms();
  bad.doors[0].x0 = bad.doors[0].x1 = 4.0;  // not on a wall of its rooms
  EXPECT_THROW(Renderer(bad, RenderConfig{}), Error);
}

TEST(Renderer, ThroughputIsReported) {
  const House h = twoRooms();
  for (int32_t threads : {1, 2}) {
    RenderConfig cfg;
    cfg.threads = threads;
    const Renderer r(h, cfg);
    std::vector<ViewImage> views;
    r.renderPanorama(2, 3, 1.5, views);  // warm-up, sizes the buffers
    const int32_t reps = 10;
    const auto t0 = std::chrono::steady_clock::now();
    for (int32_t k = 0; k < reps; ++k) r.renderPanorama(2.0 + 0.01 * k, 3, 1.5, views);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("renderer: %d thread(s): %.0f views/s at 160x120 (%.1f Mrays/s)\n", threads,
                36.0 * reps / s, 36.0 * reps * 160 * 120 / s * 1e-6);
  }
}

TEST(RendererFiles, PngWritersProduceReadableFiles) {
  const fs::path dir = scratchDir();
  const House h = twoRooms();
  const auto views = Renderer(h, RenderConfig{}).renderPanorama(2, 3, 1.5);
  writeViewPng(views[13], dir / "view.png");
  writeDepthPng(views[13], dir / "depth.png");
  writePanoramaStrip(views, dir / "pano.png");
  writePanoramaStrip(views, dir / "strip.png", /*horizonOnly=*/true);
  const cv::Mat colour = cv::imread((dir / "view.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(colour.empty());
  EXPECT_EQ(colour.cols, 160);
  EXPECT_EQ(colour.rows, 120);
  EXPECT_EQ(colour.type(), CV_8UC3);
  // The file holds the same pixels (BGR on disk).
  EXPECT_EQ(colour.at<cv::Vec3b>(60, 80)[2], views[13].rgb[(60 * 160 + 80) * 3]);
  const cv::Mat depth = cv::imread((dir / "depth.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(depth.empty());
  EXPECT_EQ(depth.type(), CV_16UC1);
  EXPECT_EQ(depth.cols, 160);
  EXPECT_EQ(depth.rows, 120);
  EXPECT_NEAR(depth.at<uint16_t>(60, 80), views[13].depthM[60 * 160 + 80] * 1000.0, 1.0);
  const cv::Mat pano = cv::imread((dir / "pano.png").string());
  EXPECT_EQ(pano.cols, 12 * 160);
  EXPECT_EQ(pano.rows, 3 * 120);
  const cv::Mat strip = cv::imread((dir / "strip.png").string());
  EXPECT_EQ(strip.cols, 12 * 160);
  EXPECT_EQ(strip.rows, 120);
  // Failures name the file (here its folder would have to be a file's name).
  try {
    writeViewPng(views[0], dir / "depth.png" / "x.png");
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW(writePanoramaStrip({views[0]}, dir / "bad.png"), Error);

  debugCopy("bedroom_pano.png", [&](const fs::path& p) { writePanoramaStrip(views, p); });
  debugCopy("bedroom_view13.png", [&](const fs::path& p) { writeViewPng(views[13], p); });
  debugCopy("bedroom_depth13.png", [&](const fs::path& p) { writeDepthPng(views[13], p); });
  const House two = twoFloors();
  const Renderer r2(two, RenderConfig{});
  debugCopy("stairs_lower_pano.png",
            [&](const fs::path& p) { writePanoramaStrip(r2.renderPanorama(5.5, 0.5, 1.5), p); });
  debugCopy("stairs_upper_pano.png",
            [&](const fs::path& p) { writePanoramaStrip(r2.renderPanorama(5.5, 0.5, 4.5), p); });
  debugCopy("living_pano.png", [&](const fs::path& p) {
    writePanoramaStrip(Renderer(h, RenderConfig{}).renderPanorama(6.5, 3.5, 1.5), p);
  });
}

TEST(RendererFiles, DrawPlanSizeMatchesHouseExtents) {
  const fs::path dir = scratchDir();
  const House h = twoRooms();
  viz::PlanOverlay overlay;
  overlay.viewpoints = {{2, 3, 1.5}, {4.2, 3, 1.5}, {6, 3, 1.5}, {7.5, 4.5, 1.5}, {7, 1, 1.5}};
  overlay.edges = {{0, 1}, {1, 2}, {2, 3}, {2, 4}, {3, 4}};
  overlay.path = {0, 1, 2, 4};
  for (int32_t ppm : {40, 25}) {
    const fs::path file = dir / ("plan" + std::to_string(ppm) + ".png");
    viz::drawPlan(h, overlay, file, ppm);
    const viz::PlanLayout layout = viz::planLayout(h, ppm);
    EXPECT_EQ(layout.panelWidthPx,
              static_cast<int32_t>(std::ceil(9.0 * ppm)) + 2 * layout.marginPx);
    EXPECT_EQ(layout.panelHeightPx,
              static_cast<int32_t>(std::ceil(6.0 * ppm)) + 2 * layout.marginPx);
    EXPECT_EQ(layout.widthPx, layout.panelWidthPx);
    EXPECT_EQ(layout.heightPx, layout.titleHeightPx + layout.panelHeightPx + layout.legendHeightPx);
    const cv::Mat img = cv::imread(file.string());
    ASSERT_FALSE(img.empty());
    EXPECT_EQ(img.cols, layout.widthPx);
    EXPECT_EQ(img.rows, layout.heightPx);
    // The scale bar in the bottom margin: 2 m at 40 px/m (80 px; 5 m would be 200 > 150),
    // 5 m at 25 px/m (125 px). Dark pixels along its row from x = 10 to its end, none beyond.
    const int32_t barPx = (ppm == 40 ? 2 : 5) * ppm, y = layout.titleHeightPx + layout.panelHeightPx - 12;
    auto dark = [&](int32_t x) {
      const cv::Vec3b v = img.at<cv::Vec3b>(y, x);
      return v[0] < 100 && v[1] < 100 && v[2] < 100;
    };
    for (int32_t x = 10; x <= 10 + barPx; ++x) EXPECT_TRUE(dark(x)) << "ppm " << ppm << ", x " << x;
    EXPECT_FALSE(dark(10 + barPx + 3)) << "ppm " << ppm;
  }
  // Two floors side by side.
  const House two = twoFloors();
  viz::PlanOverlay o2;
  o2.viewpoints = {{2, 3, 0}, {5.5, 0.6, 0}, {5.5, 5.5, 3}, {2, 3, 3}};
  o2.edges = {{0, 1}, {1, 2}, {2, 3}};
  o2.path = {0, 1, 2, 3};
  viz::drawPlan(two, o2, dir / "plan2.png");
  const viz::PlanLayout l2 = viz::planLayout(two, 40);
  EXPECT_EQ(l2.widthPx, 2 * (280 + 2 * l2.marginPx));
  const cv::Mat img2 = cv::imread((dir / "plan2.png").string());
  EXPECT_EQ(img2.cols, l2.widthPx);
  EXPECT_EQ(img2.rows, l2.heightPx);
  // Bad overlay indices and scale.
  viz::PlanOverlay bad = overlay;
  bad.path.push_back(99);
  EXPECT_THROW(viz::drawPlan(h, bad, dir / "bad.png"), Error);
  EXPECT_THROW(viz::planLayout(h, 0), Error);

  debugCopy("plan_two_rooms.png", [&](const fs::path& p) { viz::drawPlan(h, overlay, p); });
  debugCopy("plan_two_floors.png", [&](const fs::path& p) { viz::drawPlan(two, o2, p); });
}

}  // namespace
}  // namespace winnav::world
