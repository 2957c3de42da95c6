#include "TestUtil.h"
#include "winnav/core/Angles.h"
#include "winnav/sim/Views.h"

namespace winnav::sim {
namespace {

constexpr double kStep = kViewIncrementRad;

TEST(Views, ViewIndexLayout) {
  EXPECT_EQ(kNumViews, 36);
  EXPECT_DOUBLE_EQ(viewHeadingRad(0), 0);
  EXPECT_DOUBLE_EQ(viewHeadingRad(15), 3 * kStep);
  EXPECT_DOUBLE_EQ(viewHeadingRad(35), 11 * kStep);
  EXPECT_DOUBLE_EQ(viewElevationRad(0), -kStep);
  EXPECT_DOUBLE_EQ(viewElevationRad(12), 0);
  EXPECT_DOUBLE_EQ(viewElevationRad(35), kStep);
  EXPECT_NEAR(kStep, degToRad(30), 1e-15);
}

TEST(Views, SnapHeadingWrapsAndRounds) {
  struct Case {
    double heading;
    int step;
  };
  const Case cases[] = {{0.0, 0},
                        {-0.1, 0},
                        {kTwoPi - 0.01, 0},
                        {6.2, 0},
                        {degToRad(14), 0},
                        {degToRad(16), 1},
                        {1.0, 2},
                        {kPi, 6},
                        {-kPi / 2, 9},
                        {7.0, 1},
                        {degToRad(344), 11},
                        {degToRad(346), 0},
                        {-kTwoPi * 3 + degToRad(91), 3},
                        {degToRad(209), 7}};
  for (const Case& c : cases) {
    const ViewState s = snapToView(4, c.heading, 0.0);
    EXPECT_EQ(s.node, 4);
    EXPECT_EQ(s.viewIndex, 12 + c.step) << c.heading;
    EXPECT_NEAR(s.headingRad, c.step * kStep, 1e-12) << c.heading;
    EXPECT_GE(s.headingRad, 0.0);
    EXPECT_LT(s.headingRad, kTwoPi);
    EXPECT_DOUBLE_EQ(s.elevationRad, 0.0);
  }
}

TEST(Views, SnapElevationLevels) {
  struct Case {
    double elevation;
    int level;
  };
  const Case cases[] = {{0.0, 1},
                        {kStep / 2, 1},  // ±15° belong to the horizon level
                        {-kStep / 2, 1},
                        {degToRad(15), 1},
                        {degToRad(-15), 1},
                        {kStep / 2 + 1e-9, 2},
                        {-kStep / 2 - 1e-9, 0},
                        {-0.3, 0},
                        {0.3, 2},
                        {-1.5, 0},
                        {1.5, 2},
                        {degToRad(-30), 0},
                        {degToRad(30), 2}};
  for (const Case& c : cases) {
    const ViewState s = snapToView(0, degToRad(92), c.elevation);
    EXPECT_EQ(s.viewIndex, 12 * c.level + 3) << c.elevation;
    EXPECT_NEAR(s.elevationRad, (c.level - 1) * kStep, 1e-12) << c.elevation;
  }
}

TEST(Views, TurnWrapsHeadingAndClampsElevation) {
  ViewState s = snapToView(2, degToRad(330), 0);
  ASSERT_EQ(s.viewIndex, 23);
  s = turn(s, +1, 0);  // step 11 → 0
  EXPECT_EQ(s.viewIndex, 12);
  EXPECT_DOUBLE_EQ(s.headingRad, 0);
  EXPECT_EQ(s.node, 2);
  s = turn(s, -1, 0);  // 0 → 11
  EXPECT_EQ(s.viewIndex, 23);
  EXPECT_NEAR(s.headingRad, 11 * kStep, 1e-12);
  s = turn(s, 0, +1);
  EXPECT_EQ(s.viewIndex, 35);
  EXPECT_NEAR(s.elevationRad, kStep, 1e-12);
  s = turn(s, 0, +1);  // already at the top
  EXPECT_EQ(s.viewIndex, 35);
  EXPECT_NEAR(s.elevationRad, kStep, 1e-12);
  s = turn(s, +5, -3);  // signs only: one step each
  EXPECT_EQ(s.viewIndex, 12);
  s = turn(s, 0, -1);
  EXPECT_EQ(s.viewIndex, 0);
  EXPECT_NEAR(s.elevationRad, -kStep, 1e-12);
  s = turn(s, 0, -1);  // already at the bottom
  EXPECT_EQ(s.viewIndex, 0);
  s = turn(s, 0, 0);
  EXPECT_EQ(s.viewIndex, 0);
  // A full circle of right turns comes back.
  ViewState t = snapToView(0, degToRad(60), 0.4);
  const int start = t.viewIndex;
  for (int i = 0; i < 12; ++i) t = turn(t, 1, 0);
  EXPECT_EQ(t.viewIndex, start);
}

TEST(Views, CameraHalfFov) {
  CameraConfig cam;
  EXPECT_NEAR(cam.halfHfovRad(), degToRad(40), 1e-12);
  EXPECT_NO_THROW(cam.validate());
  cam.widthPx = 0;
  EXPECT_THROW(cam.validate(), Error);
  cam = CameraConfig{};
  cam.vfovRad = 4;
  EXPECT_THROW(cam.validate(), Error);
}

}  // namespace
}  // namespace winnav::sim
