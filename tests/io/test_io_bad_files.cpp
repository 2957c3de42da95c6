// Every loader rejects malformed input with a winnav::Error naming the file and the entry or
// field (SPEC section 14). One broken file per case lives in tests/data/bad/.
#include <functional>
#include <utility>
#include <vector>

#include "TestUtil.h"
#include "winnav/io/Connectivity.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/JsonReader.h"
#include "winnav/io/ReverieObjects.h"
#include "winnav/io/RoomLabels.h"

namespace winnav::io {
namespace {

using test::errorMessage;
using ::testing::AllOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

fs::path bad(const std::string& sub) { return test::dataDir() / "bad" / sub; }

std::string connectivityError(const std::string& scan) {
  const fs::path file = bad("connectivity") / (scan + "_connectivity.json");
  EXPECT_TRUE(fs::exists(file)) << file;
  const std::string msg = errorMessage([&] { loadConnectivity(file); });
  EXPECT_THAT(msg, HasSubstr(file.filename().string()));
  return msg;
}

TEST(ConnectivityBadFiles, NotJson) {
  EXPECT_THAT(connectivityError("notjson"), HasSubstr("not valid JSON"));
}

TEST(ConnectivityBadFiles, Truncated) {
  EXPECT_THAT(connectivityError("truncated"), HasSubstr("not valid JSON at byte"));
}

TEST(ConnectivityBadFiles, Empty) { EXPECT_THAT(connectivityError("empty"), HasSubstr("empty")); }

TEST(ConnectivityBadFiles, MissingFile) {
  const fs::path file = bad("connectivity") / "nosuchscan_connectivity.json";
  EXPECT_THAT(errorMessage([&] { loadConnectivity(file); }),
              AllOf(HasSubstr("nosuchscan_connectivity.json"), HasSubstr("cannot open")));
}

TEST(ConnectivityBadFiles, WrongFileName) {
  const fs::path file = test::dataDir() / "good" / "R2R" / "R2R_val_seen.json";
  EXPECT_THAT(errorMessage([&] { loadConnectivity(file); }),
              AllOf(HasSubstr("R2R_val_seen.json"), HasSubstr("<scan>_connectivity.json")));
}

TEST(ConnectivityBadFiles, TopLevelNotArray) {
  EXPECT_THAT(connectivityError("notarray"), HasSubstr("expected an array"));
}

TEST(ConnectivityBadFiles, ImageIdWrongType) {
  EXPECT_THAT(connectivityError("imageidtype"),
              AllOf(HasSubstr("entry 1"), HasSubstr("field 'image_id'"),
                    HasSubstr("expected a string"), HasSubstr("42")));
}

TEST(ConnectivityBadFiles, PoseWith15Elements) {
  EXPECT_THAT(connectivityError("pose15"), AllOf(HasSubstr("entry 1"), HasSubstr("field 'pose'"),
                                                 HasSubstr("16"), HasSubstr("15")));
}

TEST(ConnectivityBadFiles, PoseElementString) {
  EXPECT_THAT(connectivityError("posestring"),
              AllOf(HasSubstr("entry 1"), HasSubstr("field 'pose'[7]"),
                    HasSubstr("expected a number"), HasSubstr("\"2.0\"")));
}

// 1e400 overflows a double. nlohmann reports it as out_of_range (not parse_error); the loader
// must still answer with a winnav::Error naming the file.
TEST(ConnectivityBadFiles, PoseElementOverflowsDouble) { connectivityError("posehuge"); }

TEST(ConnectivityBadFiles, PoseLastRowNotHomogeneous) {
  EXPECT_THAT(connectivityError("poselastrow"),
              AllOf(HasSubstr("entry 2"), HasSubstr("field 'pose'"),
                    HasSubstr("last row must be [0, 0, 0, 1]")));
}

TEST(ConnectivityBadFiles, VisibleWrongLength) {
  EXPECT_THAT(connectivityError("visiblelen"),
              AllOf(HasSubstr("entry 2"), HasSubstr("field 'visible'"),
                    HasSubstr("expected 3 elements, got 2")));
}

TEST(ConnectivityBadFiles, FlagNotBoolean) {
  EXPECT_THAT(
      connectivityError("flagtype"),
      AllOf(HasSubstr("entry 0"), HasSubstr("field 'visible'[2]"), HasSubstr("true or false")));
}

TEST(ConnectivityBadFiles, AsymmetricUnobstructed) {
  EXPECT_THAT(connectivityError("asymmetric"),
              AllOf(HasSubstr("entry 1"), HasSubstr("'bbb'"), HasSubstr("entry 2"),
                    HasSubstr("'ccc'"), HasSubstr("unobstructed"), HasSubstr("symmetric")));
}

TEST(ConnectivityBadFiles, SelfUnobstructed) {
  EXPECT_THAT(connectivityError("selfunobstructed"),
              AllOf(HasSubstr("entry 1"), HasSubstr("field 'unobstructed'[1]"), HasSubstr("'bbb'"),
                    HasSubstr("itself")));
}

TEST(ConnectivityBadFiles, DuplicateImageId) {
  EXPECT_THAT(
      connectivityError("duplicateid"),
      AllOf(HasSubstr("entry 2"), HasSubstr("field 'image_id'"), HasSubstr("duplicate id 'aaa'")));
}

TEST(ConnectivityBadFiles, MissingIncluded) {
  EXPECT_THAT(connectivityError("missingincluded"),
              AllOf(HasSubstr("entry 2"), HasSubstr("missing field 'included'")));
}

// ---- R2R / REVERIE ----

std::string r2rError(const std::string& name) {
  const fs::path file = bad("R2R") / (name + ".json");
  EXPECT_TRUE(fs::exists(file)) << file;
  const std::string msg = errorMessage([&] { loadR2R(file); });
  EXPECT_THAT(msg, HasSubstr(file.filename().string()));
  return msg;
}

TEST(R2RBadFiles, MissingPath) {
  EXPECT_THAT(r2rError("missing_path"),
              AllOf(HasSubstr("entry 1"), HasSubstr("missing field 'path'")));
}

TEST(R2RBadFiles, PathNotArray) {
  EXPECT_THAT(r2rError("path_not_array"), AllOf(HasSubstr("entry 1"), HasSubstr("field 'path'"),
                                                HasSubstr("expected an array")));
}

TEST(R2RBadFiles, PathElementNotString) {
  EXPECT_THAT(
      r2rError("path_element_int"),
      AllOf(HasSubstr("entry 1"), HasSubstr("field 'path'[1]"), HasSubstr("expected a string")));
}

TEST(R2RBadFiles, HeadingString) {
  EXPECT_THAT(r2rError("heading_string"),
              AllOf(HasSubstr("entry 1"), HasSubstr("field 'heading'"),
                    HasSubstr("expected a number"), HasSubstr("\"3.5\"")));
}

TEST(R2RBadFiles, InstructionsEmpty) {
  EXPECT_THAT(r2rError("instructions_empty"),
              AllOf(HasSubstr("entry 1"), HasSubstr("field 'instructions'")));
}

TEST(R2RBadFiles, DuplicatePathId) {
  EXPECT_THAT(r2rError("duplicate_path_id"),
              AllOf(HasSubstr("entry 1"), HasSubstr("duplicate id '7'")));
}

TEST(R2RBadFiles, NegativeDistance) {
  EXPECT_THAT(r2rError("negative_distance"),
              AllOf(HasSubstr("entry 1"), HasSubstr("field 'distance'"), HasSubstr("negative"),
                    HasSubstr("-1.25")));
}

TEST(R2RBadFiles, PathIdFloat) {
  EXPECT_THAT(r2rError("path_id_float"), AllOf(HasSubstr("entry 1"), HasSubstr("field 'path_id'"),
                                               HasSubstr("integer"), HasSubstr("8.5")));
}

TEST(R2RBadFiles, TopLevelNotList) {
  EXPECT_THAT(r2rError("not_a_list"), HasSubstr("expected an array"));
}

std::string reverieError(const std::string& name) {
  const fs::path file = bad("REVERIE") / (name + ".json");
  EXPECT_TRUE(fs::exists(file)) << file;
  const std::string msg = errorMessage([&] { loadReverie(file); });
  EXPECT_THAT(msg, HasSubstr(file.filename().string()));
  return msg;
}

TEST(ReverieBadFiles, IdDoesNotMatchPathIdAndObjId) {
  EXPECT_THAT(reverieError("id_mismatch"), AllOf(HasSubstr("entry 1"), HasSubstr("field 'id'"),
                                                 HasSubstr("'8_6'"), HasSubstr("'8_5'")));
}

TEST(ReverieBadFiles, ObjIdFloat) {
  EXPECT_THAT(reverieError("objid_float"), AllOf(HasSubstr("entry 1"), HasSubstr("field 'objId'"),
                                                 HasSubstr("integer"), HasSubstr("1.5")));
}

TEST(ReverieBadFiles, MissingId) {
  EXPECT_THAT(reverieError("missing_id"),
              AllOf(HasSubstr("entry 1"), HasSubstr("missing field 'id'")));
}

// ---- BBox / objpos ----

std::string bboxError(const std::string& name) {
  const fs::path file = bad("BBox") / (name + ".json");
  EXPECT_TRUE(fs::exists(file)) << file;
  const std::string msg = errorMessage([&] { loadBBoxFile(file); });
  EXPECT_THAT(msg, HasSubstr(file.filename().string()));
  return msg;
}

TEST(BBoxBadFiles, VisiblePosOutOfRange) {
  EXPECT_THAT(bboxError("tiny_view36"),
              AllOf(HasSubstr("key '3'"), HasSubstr("field 'visible_pos'[1]"), HasSubstr("0..35"),
                    HasSubstr("36")));
}

TEST(BBoxBadFiles, BoxCountMismatch) {
  EXPECT_THAT(bboxError("tiny_boxcount"), AllOf(HasSubstr("key '3'"), HasSubstr("field 'bbox2d'"),
                                                HasSubstr("expected 2 elements, got 1")));
}

TEST(BBoxBadFiles, WrongTopLevelKey) {
  EXPECT_THAT(bboxError("tiny_wrongkey"),
              AllOf(HasSubstr("top-level key"), HasSubstr("'wrongkey'")));
}

TEST(BBoxBadFiles, ObjectIdNotInteger) {
  EXPECT_THAT(bboxError("tiny_objkey"), AllOf(HasSubstr("key 'abc'"), HasSubstr("object id")));
}

TEST(BBoxBadFiles, DirWithABadFileFails) {
  const std::string msg = errorMessage([&] { loadBBoxDir(bad("BBox"), {"tiny"}); });
  EXPECT_THAT(msg, HasSubstr("tiny_"));
}

TEST(ObjectPositionsBadFiles, TwoElementPosition) {
  const fs::path file = bad("objpos") / "objpos_2elem.json";
  EXPECT_THAT(errorMessage([&] { loadObjectPositions(file); }),
              AllOf(HasSubstr("objpos_2elem.json"), HasSubstr("key 'tiny'"), HasSubstr("key '5'"),
                    HasSubstr("expected 3 elements, got 2")));
}

TEST(ObjectPositionsBadFiles, NonNumericCoordinate) {
  const fs::path file = bad("objpos") / "objpos_string.json";
  EXPECT_THAT(errorMessage([&] { loadObjectPositions(file); }),
              AllOf(HasSubstr("objpos_string.json"), HasSubstr("key '3'[1]"),
                    HasSubstr("expected a number")));
}

// ---- vp2room_label ----

std::string roomsError(const std::string& name) {
  const fs::path file = bad("regions") / (name + ".json");
  EXPECT_TRUE(fs::exists(file)) << file;
  const std::string msg = errorMessage([&] { loadRoomLabels(file); });
  EXPECT_THAT(msg, HasSubstr(file.filename().string()));
  return msg;
}

TEST(RoomLabelsBadFiles, UnknownLabelCode) {
  EXPECT_THAT(roomsError("unknown_label"), AllOf(HasSubstr("key 'tiny'"), HasSubstr("key 'bbb'"),
                                                 HasSubstr("field 'label'"), HasSubstr("'q'")));
}

TEST(RoomLabelsBadFiles, LabelIndexDisagrees) {
  EXPECT_THAT(roomsError("label_index_mismatch"),
              AllOf(HasSubstr("key 'bbb'"), HasSubstr("field 'label_index'"), HasSubstr("'b'")));
}

TEST(RoomLabelsBadFiles, RegionIndexNotNumeric) {
  EXPECT_THAT(roomsError("region_index_abc"),
              AllOf(HasSubstr("key 'ccc'"), HasSubstr("field 'region_index'"), HasSubstr("abc")));
}

TEST(RoomLabelsBadFiles, PositionTwoElements) {
  EXPECT_THAT(roomsError("position_2"), AllOf(HasSubstr("key 'aaa'"), HasSubstr("field 'position'"),
                                              HasSubstr("expected 3 elements, got 2")));
}

// ---- JsonReader accessors directly ----

TEST(JsonReader, AccessorsRejectWrongTypes) {
  const JsonWhere at("f.json");
  const Json doc = Json::parse(R"({"s": "x", "n": 1.5, "i": 3, "b": true, "a": [1, 2]})");
  EXPECT_EQ(asString(doc["s"], at), "x");
  EXPECT_DOUBLE_EQ(asFiniteNumber(doc["n"], at), 1.5);
  EXPECT_EQ(asInt(doc["i"], at), 3);
  EXPECT_EQ(asInt(Json(4.0), at), 4);
  EXPECT_TRUE(asBool(doc["b"], at));
  EXPECT_EQ(asArray(doc["a"], at, 2).size(), 2u);
  EXPECT_THAT(errorMessage([&] { asArray(doc["a"], at.field("a"), 3); }),
              AllOf(HasSubstr("f.json: field 'a'"), HasSubstr("expected 3 elements, got 2")));
  EXPECT_THAT(errorMessage([&] { asInt(doc["n"], at.entry(2).field("n")); }),
              HasSubstr("f.json: entry 2: field 'n': expected an integer"));
  EXPECT_THAT(errorMessage([&] { asBool(Json(1), at); }), HasSubstr("true or false"));
  EXPECT_THAT(errorMessage([&] { requireField(doc, "zz", at); }), HasSubstr("missing field 'zz'"));
  EXPECT_THAT(errorMessage([&] { requireField(Json::array(), "zz", at); }),
              HasSubstr("expected an object"));
  EXPECT_DOUBLE_EQ(asNumberOrNumericString(Json("1.25"), at), 1.25);
  EXPECT_DOUBLE_EQ(asNumberOrNumericString(Json(2), at), 2.0);
  EXPECT_THAT(errorMessage([&] { asNumberOrNumericString(Json("1.25x"), at); }),
              HasSubstr("expected a number"));
  EXPECT_THAT(errorMessage([&] { asNumberOrNumericString(Json(""), at); }),
              HasSubstr("expected a number"));
  EXPECT_THAT(errorMessage([&] { asNumberOrNumericString(Json("nan"), at); }),
              HasSubstr("expected a number"));
  EXPECT_THAT(errorMessage([&] { asFiniteNumber(Json(std::nan("")), at); }), HasSubstr("finite"));
  // Integers beyond int64: no silent wrap-around (2^64 - 1 would become -1) and no undefined
  // float-to-integer cast.
  EXPECT_THAT(errorMessage([&] { asInt(Json::parse("18446744073709551615"), at); }),
              HasSubstr("out of range"));
  EXPECT_THAT(errorMessage([&] { asInt(Json(1e300), at); }), HasSubstr("expected an integer"));
  EXPECT_EQ(asInt(Json::parse("9223372036854775807"), at), INT64_MAX);
  EXPECT_LE(describe(Json(std::string(200, 'x'))).size(), 60u);
}

// 100,000 levels of nesting in a value of the wrong type: refused before parsing, with the file
// and the byte named, by every loader (they all read through readJsonFile / parseJson).
TEST(JsonBadFiles, DeepNestingIsRefusedBeforeItIsParsed) {
  test::TempDir dir;
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const fs::path r2r = dir.path() / "R2R_train.json", conn = dir.path() / "deep_connectivity.json";
  test::writeText(r2r, "[{\"path_id\": " + deep + "}]");
  test::writeText(conn, deep);
  for (const auto& [file, load] : std::vector<std::pair<fs::path, std::function<void()>>>{
           {r2r, [&] { loadR2R(r2r); }}, {conn, [&] { loadConnectivity(conn); }}}) {
    const std::string msg = errorMessage(load);
    EXPECT_THAT(msg, AllOf(HasSubstr(file.filename().string()), HasSubstr("nested more than 256 levels deep at byte")))
        << msg;
  }
  // The limit counts brackets outside strings only, and allows exactly kMaxJsonDepth levels.
  const std::string atLimit = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
  EXPECT_EQ(parseJson(atLimit, "x").dump().size(), atLimit.size());
  EXPECT_THAT(errorMessage([&] { parseJson("[" + atLimit + "]", "x.json"); }), HasSubstr("x.json: JSON nested more than"));
  const Json quoted = parseJson("{\"a\": \"" + std::string(1000, '[') + "\\\"{\"}", "q");
  EXPECT_EQ(quoted.at("a").get<std::string>(), std::string(1000, '[') + "\"{");
}

}  // namespace
}  // namespace winnav::io
