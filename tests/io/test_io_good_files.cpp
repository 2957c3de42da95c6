// Well-formed files load to exactly what they hold.
#include "TestUtil.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/io/RoomLabels.h"

namespace winnav::io {
namespace {

using test::errorMessage;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

fs::path good() { return test::dataDir() / "good"; }

TEST(ConnectivityFiles, RoundTripOfHandBuiltScan) {
  ScanConnectivity sc = test::makeScan(
      "roundtrip",
      {{"v0", 0.5, -1.25, 1.5}, {"v1", 2, 3, 1.6, false}, {"v2", -4, 0.125, 0}, {"v3", 1e-3, 7, 2}},
      {{0, 2}, {2, 3}, {1, 3}});
  sc.viewpoints[0].visible[1] = sc.viewpoints[1].visible[0] = 1;  // visible, not unobstructed
  sc.viewpoints[2].heightM = 1.25;
  sc.viewpoints[3].pose = {0, -1, 0, 0.001, 1, 0, 0, 7, 0, 0, 1, 2, 0, 0, 0, 1};  // rotated
  test::TempDir tmp;
  const fs::path file = tmp.path() / "roundtrip_connectivity.json";
  test::writeText(file, test::connectivityJson(sc));
  const ScanConnectivity loaded = loadConnectivity(file);
  EXPECT_EQ(loaded.scan, "roundtrip");
  ASSERT_EQ(loaded.viewpoints.size(), sc.viewpoints.size());
  for (size_t i = 0; i < sc.viewpoints.size(); ++i) {
    const auto& a = sc.viewpoints[i];
    const auto& b = loaded.viewpoints[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.pose, b.pose) << i;
    EXPECT_EQ(a.included, b.included) << i;
    EXPECT_EQ(a.visible, b.visible) << i;
    EXPECT_EQ(a.unobstructed, b.unobstructed) << i;
    EXPECT_DOUBLE_EQ(a.heightM, b.heightM) << i;
  }
  const auto p = loaded.viewpoints[3].position();
  EXPECT_DOUBLE_EQ(p[0], 0.001);
  EXPECT_DOUBLE_EQ(p[1], 7);
  EXPECT_DOUBLE_EQ(p[2], 2);
}

TEST(ConnectivityFiles, CheckedInTinyScan) {
  const ScanConnectivity sc = loadConnectivity(good() / "connectivity" / "tiny_connectivity.json");
  EXPECT_EQ(sc.scan, "tiny");
  ASSERT_EQ(sc.viewpoints.size(), 3u);
  EXPECT_EQ(sc.viewpoints[2].id, "ccc");
  EXPECT_DOUBLE_EQ(sc.viewpoints[2].heightM, 1.4);
  EXPECT_THAT(sc.viewpoints[1].unobstructed, ElementsAre(1, 0, 1));
  EXPECT_THAT(sc.viewpoints[0].visible, ElementsAre(0, 1, 1));
}

TEST(ConnectivityFiles, ScanList) {
  test::TempDir tmp;
  test::writeText(tmp.path() / "scans.txt", "a\n\nb \r\nc\n");
  EXPECT_THAT(loadScanList(tmp.path() / "scans.txt"), ElementsAre("a", "b", "c"));
  test::writeText(tmp.path() / "dup.txt", "a\nb\na\n");
  EXPECT_THAT(errorMessage([&] { loadScanList(tmp.path() / "dup.txt"); }),
              AllOf(HasSubstr("dup.txt"), HasSubstr("line 3"), HasSubstr("duplicate scan 'a'")));
  test::writeText(tmp.path() / "none.txt", "\n\n");
  EXPECT_THAT(errorMessage([&] { loadScanList(tmp.path() / "none.txt"); }), HasSubstr("no scans"));
}

TEST(DatasetPathsFiles, OpenAndLayout) {
  const DatasetPaths paths = DatasetPaths::open(good());
  EXPECT_EQ(paths.connectivity("tiny"), good() / "connectivity" / "tiny_connectivity.json");
  EXPECT_EQ(paths.episodes(Task::kR2R, "val_seen"), good() / "R2R" / "R2R_val_seen.json");
  EXPECT_EQ(paths.episodes(Task::kReverie, "val_seen"),
            good() / "REVERIE" / "REVERIE_val_seen.json");
  EXPECT_THAT(errorMessage([&] { paths.episodes(Task::kR2R, "train"); }),
              AllOf(HasSubstr("R2R_train.json"), HasSubstr("'train'"), HasSubstr("(valid: val_seen)")));
  test::TempDir tmp;
  EXPECT_THAT(errorMessage([&] { DatasetPaths::open(tmp.path()); }), HasSubstr("scans.txt"));
  EXPECT_THAT(errorMessage([&] { DatasetPaths::open(tmp.path() / "absent"); }),
              HasSubstr("not a directory"));
}

TEST(EpisodeFiles, R2R) {
  const auto eps = loadR2R(good() / "R2R" / "R2R_val_seen.json");
  ASSERT_EQ(eps.size(), 2u);
  EXPECT_EQ(eps[0].id, "7");
  EXPECT_EQ(eps[0].pathId, 7);
  EXPECT_EQ(eps[0].scan, "tiny");
  EXPECT_THAT(eps[0].path, ElementsAre("aaa", "bbb"));
  EXPECT_DOUBLE_EQ(eps[0].headingRad, 1.0);
  ASSERT_TRUE(eps[0].distanceM.has_value());
  EXPECT_DOUBLE_EQ(*eps[0].distanceM, 2.0);
  EXPECT_EQ(eps[0].instructions.size(), 3u);
  EXPECT_EQ(eps[1].instructions.size(), 2u);
  EXPECT_EQ(eps[1].instrId(1), "8_1");
  EXPECT_FALSE(eps[1].objId.has_value());
  EXPECT_EQ(loadEpisodes(Task::kR2R, good() / "R2R" / "R2R_val_seen.json").size(), 2u);
}

TEST(EpisodeFiles, R2RTestSplitWithoutDistance) {
  test::TempDir tmp;
  test::writeText(tmp.path() / "R2R_test.json",
                  R"([{"scan": "s", "path_id": 3, "path": ["x"], "heading": 0.5,
                       "instructions": ["a", "b", "c"]}])");
  const auto eps = loadR2R(tmp.path() / "R2R_test.json");
  ASSERT_EQ(eps.size(), 1u);
  EXPECT_FALSE(eps[0].distanceM.has_value());
  EXPECT_EQ(eps[0].path.size(), 1u);
}

TEST(EpisodeFiles, Reverie) {
  const auto eps = loadReverie(good() / "REVERIE" / "REVERIE_val_seen.json");
  ASSERT_EQ(eps.size(), 2u);
  EXPECT_EQ(eps[0].id, "7_3");
  EXPECT_EQ(eps[0].instrId(1), "7_3_1");
  ASSERT_TRUE(eps[1].objId.has_value());
  EXPECT_EQ(*eps[1].objId, 5);
  EXPECT_EQ(eps[1].pathId, 8);
  EXPECT_FALSE(eps[1].distanceM.has_value());
}

TEST(EpisodeFiles, TaskNames) {
  EXPECT_EQ(parseTask("r2r"), Task::kR2R);
  EXPECT_EQ(parseTask("REVERIE"), Task::kReverie);
  EXPECT_STREQ(taskName(Task::kReverie), "reverie");
  EXPECT_THAT(errorMessage([] { parseTask("soon"); }), HasSubstr("'soon'"));
}

TEST(ReverieObjectFiles, BBoxFile) {
  const auto objs = loadBBoxFile(good() / "REVERIE" / "BBox" / "tiny_bbb.json");
  EXPECT_EQ(objs.scan, "tiny");
  EXPECT_EQ(objs.viewpoint, "bbb");
  ASSERT_EQ(objs.objects.size(), 2u);
  const BBoxObject* lamp = nullptr;
  for (const auto& o : objs.objects) {
    if (o.objId == 3) lamp = &o;
  }
  ASSERT_NE(lamp, nullptr);
  EXPECT_EQ(lamp->name, "lamp");
  EXPECT_THAT(lamp->visibleViews, ElementsAre(12, 13));
  ASSERT_EQ(lamp->boxesPx.size(), 2u);
  EXPECT_FLOAT_EQ(lamp->boxesPx[0][3], 40.f);
}

TEST(ReverieObjectFiles, BBoxDirSortedAndFiltered) {
  const auto all = loadBBoxDir(good() / "REVERIE" / "BBox", {});
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].viewpoint, "bbb");
  EXPECT_EQ(all[1].viewpoint, "ccc");
  EXPECT_TRUE(loadBBoxDir(good() / "REVERIE" / "BBox", {"other"}).empty());
  // "tin" is a prefix of "tiny" but not the scan.
  EXPECT_TRUE(loadBBoxDir(good() / "REVERIE" / "BBox", {"tin"}).empty());
  EXPECT_EQ(loadBBoxDir(good() / "REVERIE" / "BBox", {"tiny"}).size(), 2u);
}

TEST(ReverieObjectFiles, ObjectPositions) {
  const auto pos = loadObjectPositions(good() / "REVERIE" / "objpos.json");
  ASSERT_EQ(pos.count("tiny"), 1u);
  const auto& tiny = pos.at("tiny");
  ASSERT_EQ(tiny.size(), 2u);
  EXPECT_DOUBLE_EQ(tiny.at(5)[1], 6.5);
  EXPECT_DOUBLE_EQ(tiny.at(3)[2], 1.0);
}

TEST(RoomLabelFiles, LoadsCodesIndicesAndNumericStrings) {
  const RoomLabels labels = loadRoomLabels(good() / "regions" / "vp2room_label.json");
  EXPECT_THAT(labels.codes, ElementsAre("a", "b", "k"));
  EXPECT_EQ(labels.names[2], "kitchen");
  const RoomLabel* aaa = labels.find("tiny", "aaa");
  ASSERT_NE(aaa, nullptr);
  EXPECT_EQ(aaa->code, "k");
  EXPECT_EQ(aaa->labelIndex, 2);
  EXPECT_EQ(aaa->regionIndex, 0);
  EXPECT_DOUBLE_EQ(aaa->position[2], 1.5);
  const RoomLabel* bbb = labels.find("tiny", "bbb");
  ASSERT_NE(bbb, nullptr);
  EXPECT_EQ(bbb->regionIndex, 3);
  EXPECT_EQ(bbb->labelIndex, 1);
  const RoomLabel* ccc = labels.find("tiny", "ccc");
  ASSERT_NE(ccc, nullptr);
  EXPECT_EQ(ccc->labelIndex, 0);  // no label_index stored: from the table
  EXPECT_DOUBLE_EQ(ccc->position[0], 3.0);
  EXPECT_EQ(labels.find("tiny", "zzz"), nullptr);
  EXPECT_EQ(labels.find("other", "aaa"), nullptr);
}

}  // namespace
}  // namespace winnav::io
