#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>
#include <string>
#include <stdexcept>
#include <vector>

#include "TestUtil.h"
#include "winnav/core/Angles.h"
#include "winnav/core/BoundedRead.h"
#include "winnav/core/Error.h"
#include "winnav/core/Parallel.h"
#include "winnav/core/Paths.h"
#include "winnav/core/ProgressBar.h"
#include "winnav/core/Rng.h"

namespace winnav {
namespace {

using ::testing::HasSubstr;

TEST(Angles, WrapTwoPiStaysInRange) {
  EXPECT_DOUBLE_EQ(wrapTwoPi(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrapTwoPi(1.0), 1.0);
  EXPECT_NEAR(wrapTwoPi(-0.1), kTwoPi - 0.1, 1e-12);
  EXPECT_NEAR(wrapTwoPi(kTwoPi + 0.25), 0.25, 1e-12);
  EXPECT_NEAR(wrapTwoPi(-3 * kTwoPi - 0.5), kTwoPi - 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(wrapTwoPi(kTwoPi), 0.0);
  // A tiny negative must not come back as 2π.
  const double tiny = wrapTwoPi(-1e-18);
  EXPECT_GE(tiny, 0.0);
  EXPECT_LT(tiny, kTwoPi);
  for (double x = -20; x < 20; x += 0.37) {
    const double w = wrapTwoPi(x);
    EXPECT_GE(w, 0.0);
    EXPECT_LT(w, kTwoPi);
    EXPECT_NEAR(std::remainder(w - x, kTwoPi), 0.0, 1e-9);
  }
  EXPECT_DOUBLE_EQ(degToRad(180), kPi);
}

// The time left at the average rate so far: 10 of 40 units in 30 s leaves 90 s.
TEST(ProgressBar, EtaFromTheAverageRateSoFar) {
  EXPECT_EQ(winnav::etaText(30, 10, 30), "ETA 1m30s");
  EXPECT_EQ(winnav::etaText(2, 4, 6), "ETA 3s");
  EXPECT_EQ(winnav::etaText(3600, 1, 2), "ETA 2h00m");
  EXPECT_EQ(winnav::etaText(3, 0, 10), "ETA ?");
  EXPECT_EQ(winnav::etaText(3, 5, 0), "done");
  EXPECT_EQ(winnav::progressBar(0.5), "[##########----------]");
}

TEST(Error, CheckThrowsWithStreamedMessage) {
  try {
    WINNAV_CHECK(1 + 1 == 3, "file.json", ": entry ", 4, ": field 'x': got ", 2.5);
    FAIL() << "WINNAV_CHECK did not throw";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "file.json: entry 4: field 'x': got 2.5");
  }
  EXPECT_NO_THROW(WINNAV_CHECK(true, "never"));
  EXPECT_THROW(fail("boom"), Error);
  // winnav::Error is a std::runtime_error, so generic handlers catch it.
  EXPECT_THROW(fail("boom"), std::runtime_error);
}

TEST(Parallel, VisitsEveryIndexOnce) {
  for (int threads : {1, 2, 5}) {
    std::vector<std::atomic<int>> hits(1000);
    parallelFor(
        1000, [&](int64_t i) { hits[static_cast<size_t>(i)]++; }, threads);
    for (size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i].load(), 1) << i << " " << threads;
  }
  int calls = 0;
  parallelFor(
      0, [&](int64_t) { ++calls; }, 4);
  EXPECT_EQ(calls, 0);
}

TEST(Parallel, RethrowsTheItemException) {
  std::atomic<int> done{0};
  try {
    parallelFor(
        200,
        [&](int64_t i) {
          if (i == 77) fail("item 77 failed");
          done++;
        },
        3);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("item 77 failed"));
  }
}

TEST(Parallel, DefaultThreadCountHonoursEnvironment) {
  const char* old = std::getenv("WINNAV_THREADS");
  const std::string saved = old ? old : "";
  setenv("WINNAV_THREADS", "3", 1);
  EXPECT_EQ(defaultThreadCount(), 3);
  if (old) {
    setenv("WINNAV_THREADS", saved.c_str(), 1);
  } else {
    unsetenv("WINNAV_THREADS");
  }
  EXPECT_GE(defaultThreadCount(), 1);
}

TEST(Rng, SeededStreamsAreReproducibleAndDistinct) {
  Rng a(42), b(42), c(43);
  std::vector<int64_t> va, vb, vc;
  for (int i = 0; i < 50; ++i) {
    va.push_back(a.uniformInt(0, 1000000));
    vb.push_back(b.uniformInt(0, 1000000));
    vc.push_back(c.uniformInt(0, 1000000));
  }
  EXPECT_EQ(va, vb);
  EXPECT_NE(va, vc);
  Rng i0 = Rng::forItem(7, 0), i0b = Rng::forItem(7, 0), i1 = Rng::forItem(7, 1);
  const int64_t x0 = i0.uniformInt(0, 1 << 30);
  EXPECT_EQ(x0, i0b.uniformInt(0, 1 << 30));
  EXPECT_NE(x0, i1.uniformInt(0, 1 << 30));
  std::set<int64_t> values;
  Rng r(1);
  for (int i = 0; i < 2000; ++i) {
    const int64_t v = r.uniformInt(-2, 2);
    ASSERT_GE(v, -2);
    ASSERT_LE(v, 2);
    values.insert(v);
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
  EXPECT_EQ(values.size(), 5u);
}

TEST(Paths, SharedDataDirFollowsEnvironment) {
  const char* old = std::getenv("WINNAV_SHARED_DATA");
  const std::string saved = old ? old : "";
  test::TempDir tmp;
  setenv("WINNAV_SHARED_DATA", tmp.path().c_str(), 1);
  EXPECT_FALSE(sharedDataDir().has_value()) << "a folder without mp3d/ is not the shared data";
  std::filesystem::create_directories(tmp.path() / "mp3d");
  const auto found = sharedDataDir();
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(std::filesystem::weakly_canonical(*found),
            std::filesystem::weakly_canonical(tmp.path()));
  if (old) {
    setenv("WINNAV_SHARED_DATA", saved.c_str(), 1);
  } else {
    unsetenv("WINNAV_SHARED_DATA");
  }
}

// Inputs are read with a limit that holds for devices and pipes too (/dev/zero has no size).
TEST(BoundedRead, DevicesAndEndlessLinesStopAtTheLimit) {
  const std::string msg = test::errorMessage([] { readTextBounded("/dev/zero", 1 << 20); });
  EXPECT_NE(msg.find("/dev/zero: more than 1048576 bytes"), std::string::npos) << msg;
  std::istringstream endless(std::string(100, 'x'));
  std::string line;
  const std::string lineMsg = test::errorMessage([&] { getLineBounded(endless, line, "f.tsv", 3, 10); });
  EXPECT_NE(lineMsg.find("f.tsv: line 3 is longer than 10 bytes"), std::string::npos) << lineMsg;
  // Within the limit it splits as std::getline does, a last line without '\n' included.
  for (const std::string text : {"a\n\nbc\nd", "a\n\nbc\n", "", "\n"}) {
    std::istringstream x(text), y(text);
    std::vector<std::string> ours, theirs;
    for (std::string l; getLineBounded(x, l, "t", ours.size() + 1);) ours.push_back(l);
    for (std::string l; std::getline(y, l);) theirs.push_back(l);
    EXPECT_EQ(ours, theirs) << "'" << text << "'";
  }
  test::TempDir dir;
  test::writeText(dir.path() / "small.txt", "hello");
  EXPECT_EQ(readTextBounded(dir.path() / "small.txt", 5), "hello");
  EXPECT_THROW(readTextBounded(dir.path() / "small.txt", 4), Error);
}

}  // namespace
}  // namespace winnav
