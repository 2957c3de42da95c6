// Feature stores: in-memory, HDF5 (HAMT/DUET layout, float32 and float64) and TSV (R2R ResNet
// layout), conversions between them, and named errors for broken files.
#include <hdf5.h>
#include <poll.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include <chrono>
#include <thread>

#include "TestUtil.h"
#include "winnav/features/FeatureStore.h"

namespace winnav::features {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

std::vector<float> pattern(int32_t dim, float seed) {
  std::vector<float> v(static_cast<size_t>(kNumViews) * dim);
  for (size_t i = 0; i < v.size(); ++i) v[i] = std::sin(seed + 0.37f * static_cast<float>(i));
  return v;
}

InMemoryStore sampleStore() {
  InMemoryStore s(5);
  s.put("scanA_vp1", pattern(5, 1), std::vector<float>(36, 2.5f));
  s.put("scanA_vp2", pattern(5, 2));
  s.put("scanB_vp9", pattern(5, 3));
  return s;
}

void expectSame(const FeatureStore& a, const FeatureStore& b, bool withDepth) {
  ASSERT_EQ(a.keys(), b.keys());
  ASSERT_EQ(a.dim(), b.dim());
  for (const auto& key : a.keys()) {
    for (int i = 0; i < kNumViews * a.dim(); ++i) EXPECT_EQ(a.features(key)[i], b.features(key)[i]) << key;
    if (!withDepth) continue;
    ASSERT_EQ(a.depthM(key) == nullptr, b.depthM(key) == nullptr) << key;
    if (a.depthM(key)) {
      for (int i = 0; i < kNumViews; ++i) EXPECT_EQ(a.depthM(key)[i], b.depthM(key)[i]);
    }
  }
}

// Writes one HDF5 dataset of the given type and shape (for HAMT-style and broken files).
void writeDataset(const fs::path& file, const std::string& name, hid_t type,
                  const std::vector<hsize_t>& dims, const void* data, bool create = true) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = create ? H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)
                         : H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t ds = H5Dcreate2(f, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(ds, type == H5T_IEEE_F64LE ? H5T_NATIVE_DOUBLE : type == H5T_STD_I32LE ? H5T_NATIVE_INT : H5T_NATIVE_FLOAT,
           H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  H5Dclose(ds);
  H5Sclose(space);
  H5Fclose(f);
}

TEST(FeatureStore, InMemoryLookupsAndErrors) {
  const InMemoryStore s = sampleStore();
  EXPECT_EQ(s.size(), 3u);
  EXPECT_TRUE(s.contains("scanA_vp2"));
  EXPECT_FLOAT_EQ(s.features("scanA_vp2")[7], pattern(5, 2)[7]);
  ASSERT_NE(s.depthM("scanA_vp1"), nullptr);
  EXPECT_EQ(s.depthM("scanA_vp2"), nullptr);
  EXPECT_THAT(test::errorMessage([&] { s.features("nope_x"); }), HasSubstr("no features for key 'nope_x'"));
  InMemoryStore t(4);
  EXPECT_THAT(test::errorMessage([&] { t.put("k_v", std::vector<float>(10)); }),
              AllOf(HasSubstr("'k_v'"), HasSubstr("36 x 4")));
  auto bad = pattern(4, 0);
  bad[40] = NAN;
  EXPECT_THAT(test::errorMessage([&] { t.put("k_v", bad); }), AllOf(HasSubstr("[10, 0]"), HasSubstr("nan")));
  EXPECT_THROW(InMemoryStore(0), Error);
}

TEST(FeatureStoreFiles, Hdf5RoundTripKeepsValuesAndDepth) {
  test::TempDir dir;
  const InMemoryStore s = sampleStore();
  writeHdf5(s, dir.path() / "f.hdf5");
  EXPECT_FALSE(fs::exists(dir.path() / "f.hdf5.tmp"));
  const auto back = loadHdf5(dir.path() / "f.hdf5");
  expectSame(s, *back, true);
  EXPECT_EQ(back->source(), (dir.path() / "f.hdf5").string());
  // No modification times in the file: the same store written a second later is the same bytes.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  writeHdf5(s, dir.path() / "g.hdf5");
  EXPECT_EQ(test::readText(dir.path() / "f.hdf5"), test::readText(dir.path() / "g.hdf5"));
}

// Adds a float attribute of the given shape to an existing dataset of `file`.
void writeAttribute(const fs::path& file, const std::string& dataset, const char* name, hid_t type,
                    const std::vector<hsize_t>& dims, const void* data) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t ds = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t a = H5Acreate2(ds, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, type == H5T_IEEE_F64LE ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT, data);
  H5Aclose(a);
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(f);
}

// What `{k: f[k][...] for k in f}` needs: the root holds the [36, D] datasets and nothing
// else; a depth summary is an attribute of its key's dataset.
TEST(FeatureStoreFiles, Hdf5RootHoldsOnlyTheFeatureDatasets) {
  test::TempDir dir;
  const fs::path file = dir.path() / "f.hdf5";
  writeHdf5(sampleStore(), file);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5G_info_t info;
  ASSERT_GE(H5Gget_info(f, &info), 0);
  EXPECT_EQ(info.nlinks, 3u);
  for (const char* key : {"scanA_vp1", "scanA_vp2", "scanB_vp9"}) {
    H5O_info_t o;
    ASSERT_GE(H5Oget_info_by_name(f, key, &o, H5P_DEFAULT), 0) << key;
    EXPECT_EQ(o.type, H5O_TYPE_DATASET) << key;
    const hid_t ds = H5Dopen2(f, key, H5P_DEFAULT);
    EXPECT_EQ(H5Aexists(ds, kDepthAttribute) > 0, std::string(key) == "scanA_vp1") << key;
    H5Dclose(ds);
  }
  EXPECT_EQ(H5Lexists(f, "depth", H5P_DEFAULT), 0);
  H5Fclose(f);
}

// Files of earlier winnav versions keep the depth summaries in a group /depth; a float64
// attribute (h5py's default) is read too.
TEST(FeatureStoreFiles, Hdf5DepthFromTheOldGroupAndFromFloat64Attributes) {
  test::TempDir dir;
  const fs::path old = dir.path() / "old.hdf5";
  const std::vector<float> feats = pattern(5, 1), depth(36, 1.75f);
  writeDataset(old, "scanA_vp1", H5T_IEEE_F32LE, {36, 5}, feats.data());
  writeDataset(old, "scanA_vp2", H5T_IEEE_F32LE, {36, 5}, feats.data(), false);
  {
    const hid_t f = H5Fopen(old.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    H5Gclose(H5Gcreate2(f, "depth", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Fclose(f);
  }
  writeDataset(old, "depth/scanA_vp1", H5T_IEEE_F32LE, {36}, depth.data(), false);
  const auto a = loadHdf5(old);
  EXPECT_EQ(a->keys(), (std::vector<std::string>{"scanA_vp1", "scanA_vp2"}));
  ASSERT_NE(a->depthM("scanA_vp1"), nullptr);
  EXPECT_FLOAT_EQ(a->depthM("scanA_vp1")[35], 1.75f);
  EXPECT_EQ(a->depthM("scanA_vp2"), nullptr);
  const fs::path h5py = dir.path() / "h5py.hdf5";
  const std::vector<double> depth64(36, 3.25);
  writeDataset(h5py, "scanA_vp1", H5T_IEEE_F32LE, {36, 5}, feats.data());
  writeAttribute(h5py, "scanA_vp1", kDepthAttribute, H5T_IEEE_F64LE, {36}, depth64.data());
  const auto b = loadHdf5(h5py);
  ASSERT_NE(b->depthM("scanA_vp1"), nullptr);
  EXPECT_FLOAT_EQ(b->depthM("scanA_vp1")[0], 3.25f);
}

TEST(FeatureStoreBadFiles, BadDepthAttributesNameTheKeyAndTheAttribute) {
  test::TempDir dir;
  const std::vector<float> feats = pattern(5, 1), depth(36, -1.0f);
  const fs::path shape = dir.path() / "shape.hdf5", negative = dir.path() / "negative.hdf5";
  writeDataset(shape, "scanA_vp1", H5T_IEEE_F32LE, {36, 5}, feats.data());
  writeAttribute(shape, "scanA_vp1", kDepthAttribute, H5T_IEEE_F32LE, {35}, depth.data());
  EXPECT_THAT(test::errorMessage([&] { loadHdf5(shape); }),
              AllOf(HasSubstr("shape.hdf5"), HasSubstr("'scanA_vp1'"), HasSubstr("'depth_m'"), HasSubstr("[36]")));
  writeDataset(negative, "scanA_vp1", H5T_IEEE_F32LE, {36, 5}, feats.data());
  writeAttribute(negative, "scanA_vp1", kDepthAttribute, H5T_IEEE_F32LE, {36}, depth.data());
  EXPECT_THAT(test::errorMessage([&] { loadHdf5(negative); }),
              AllOf(HasSubstr("negative.hdf5"), HasSubstr("'scanA_vp1'"), HasSubstr("depth [0] is -1")));
}

TEST(FeatureStoreFiles, TsvRoundTripAndConversions) {
  test::TempDir dir;
  const InMemoryStore s = sampleStore();
  writeStore(s, dir.path() / "f.tsv");
  const auto tsv = loadStore(dir.path() / "f.tsv");
  expectSame(s, *tsv, false);  // the TSV layout has no depth
  writeStore(*tsv, dir.path() / "g.h5");
  expectSame(*tsv, *loadStore(dir.path() / "g.h5"), false);
  EXPECT_THAT(test::errorMessage([&] { loadStore(dir.path() / "f.npy"); }), HasSubstr("unknown feature file type"));
}

TEST(FeatureStoreFiles, ReadsFloat64HamtStyleFiles) {
  test::TempDir dir;
  std::vector<double> values(36 * 768);
  for (size_t i = 0; i < values.size(); ++i) values[i] = 0.001 * static_cast<double>(i % 997);
  const fs::path file = dir.path() / "vit.hdf5";
  writeDataset(file, "synthScan01_00112233445566778899aabbccddeeff", H5T_IEEE_F64LE, {36, 768}, values.data());
  const auto store = loadHdf5(file);
  EXPECT_EQ(store->dim(), 768);
  const float* f = store->features("synthScan01_00112233445566778899aabbccddeeff");
  EXPECT_FLOAT_EQ(f[1234], static_cast<float>(values[1234]));
  EXPECT_EQ(store->depthM("synthScan01_00112233445566778899aabbccddeeff"), nullptr);
}

TEST(FeatureStoreBadFiles, BrokenHdf5FilesAreRejectedWithTheKey) {
  test::TempDir dir;
  const fs::path p = dir.path();
  std::vector<float> v(36 * 8, 1.f);
  writeDataset(p / "shape.hdf5", "scan_vp", H5T_IEEE_F32LE, {35, 8}, v.data());
  EXPECT_THAT(test::errorMessage([&] { loadHdf5(p / "shape.hdf5"); }),
              AllOf(HasSubstr("shape.hdf5"), HasSubstr("'scan_vp'"), HasSubstr("[36, D]")));
  v[17] = INFINITY;
  writeDataset(p / "inf.hdf5", "scan_vp", H5T_IEEE_F32LE, {36, 8}, v.data());
  EXPECT_THAT(test::errorMessage([&] { loadHdf5(p / "inf.hdf5"); }), AllOf(HasSubstr("'scan_vp'"), HasSubstr("inf")));
  v[17] = 1.f;
  writeDataset(p / "dims.hdf5", "scan_a", H5T_IEEE_F32LE, {36, 8}, v.data());
  writeDataset(p / "dims.hdf5", "scan_b", H5T_IEEE_F32LE, {36, 4}, v.data(), false);
  EXPECT_THAT(test::errorMessage([&] { loadHdf5(p / "dims.hdf5"); }), AllOf(HasSubstr("'scan_b'"), HasSubstr("differs")));
  std::vector<int> ints(36 * 8, 3);
  writeDataset(p / "ints.hdf5", "scan_vp", H5T_STD_I32LE, {36, 8}, ints.data());
  EXPECT_THAT(test::errorMessage([&] { loadHdf5(p / "ints.hdf5"); }), HasSubstr("not floating point"));
  // Truncated: the first half of a valid file.
  writeHdf5(sampleStore(), p / "whole.hdf5");
  std::ifstream in(p / "whole.hdf5", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(p / "half.hdf5", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_THAT(test::errorMessage([&] { loadHdf5(p / "half.hdf5"); }), HasSubstr("half.hdf5"));
  EXPECT_THAT(test::errorMessage([&] { loadHdf5(p / "missing.hdf5"); }), HasSubstr("cannot open"));
}

TEST(FeatureStoreBadFiles, CheckedInBrokenFiles) {
  const fs::path bad = test::dataDir() / "bad" / "features";
  EXPECT_THAT(test::errorMessage([&] { loadStore(bad / "not_hdf5.hdf5"); }),
              AllOf(HasSubstr("not_hdf5.hdf5"), HasSubstr("not an HDF5 file")));
  EXPECT_THAT(test::errorMessage([&] { loadStore(bad / "five_columns.tsv"); }),
              AllOf(HasSubstr("five_columns.tsv"), HasSubstr("line 1"), HasSubstr("6 tab-separated")));
  EXPECT_THAT(test::errorMessage([&] { loadStore(bad / "bad_base64.tsv"); }),
              AllOf(HasSubstr("line 2"), HasSubstr("not base64")));
  EXPECT_THAT(test::errorMessage([&] { loadStore(bad / "short_features.tsv"); }),
              AllOf(HasSubstr("line 1"), HasSubstr("not 36")));
  EXPECT_THAT(test::errorMessage([&] { loadStore(bad / "nan.tsv"); }), AllOf(HasSubstr("line 1"), HasSubstr("nan")));
  // Found by the fuzzer: a compact dataset that declares [36, 74] and stores nothing made
  // libhdf5 copy from address 0.
  EXPECT_THAT(test::errorMessage([&] { loadStore(bad / "compact_without_data.hdf5"); }),
              AllOf(HasSubstr("s1h000_10233cab495e37f79bd4bf2fcfb8212f"), HasSubstr("never written")));
  // Also the fuzzer's: a damaged file on which libhdf5 asks for 2^64 - 136 bytes; the allocation
  // fails and libhdf5 finds no datasets.
  EXPECT_THAT(test::errorMessage([&] { loadStore(bad / "huge_allocation.hdf5"); }),
              AllOf(HasSubstr("huge_allocation.hdf5"), HasSubstr("no feature datasets")));
  // Two more of its finds: libhdf5 segfaults listing the root group (a symbol-table heap read
  // from address 0). The metadata walk in a child process turns that into a named error.
  for (const char* name : {"stab_iterate_segv_1.hdf5", "stab_iterate_segv_2.hdf5"}) {
    EXPECT_THAT(test::errorMessage([&] { loadStore(bad / name); }),
                AllOf(HasSubstr(name), HasSubstr("damaged HDF5 file"), HasSubstr("libhdf5 crashed")));
  }
}

TEST(FeatureStoreBadFiles, TheMetadataHelperKeepsNoPipeOfTheCallerOpen) {
  test::TempDir dir;
  writeHdf5(sampleStore(), dir.path() / "good.hdf5");
  int ends[2];
  ASSERT_EQ(::pipe(ends), 0);
  // The damaged file ends the helper, so the good file's read forks a fresh one while the
  // pipe is open.
  EXPECT_THAT(test::errorMessage([&] {
                loadStore(test::dataDir() / "bad" / "features" / "stab_iterate_segv_1.hdf5");
              }),
              HasSubstr("damaged HDF5 file"));
  expectSame(*loadStore(dir.path() / "good.hdf5"), sampleStore(), true);
  ::close(ends[1]);
  pollfd reader{ends[0], POLLIN, 0};
  // End of file at once: no process but this one held the write end.
  ASSERT_EQ(::poll(&reader, 1, 2000), 1);
  char byte = 0;
  EXPECT_EQ(::read(ends[0], &byte, 1), 0);
  ::close(ends[0]);
}

}  // namespace
}  // namespace winnav::features

namespace winnav::features {
namespace {

TEST(FeatureStoreBadFiles, TsvDuplicatesAndWindowsLineEnds) {
  test::TempDir dir;
  InMemoryStore s(2);
  s.put("scan_vp", std::vector<float>(72, 0.25f));
  writeTsv(s, dir.path() / "one.tsv");
  std::ifstream in(dir.path() / "one.tsv");
  std::string line;
  std::getline(in, line);
  std::ofstream(dir.path() / "crlf.tsv") << line << "\r\n";
  EXPECT_EQ(loadTsv(dir.path() / "crlf.tsv")->size(), 1u);
  std::ofstream(dir.path() / "twice.tsv") << line << "\n" << line << "\n";
  EXPECT_THAT(test::errorMessage([&] { loadTsv(dir.path() / "twice.tsv"); }),
              AllOf(HasSubstr("line 2"), HasSubstr("appears twice")));
  // What a TSV cannot hold is counted, so callers can say so.
  InMemoryStore withDepth(2);
  withDepth.put("scan_vp", std::vector<float>(72, 0.25f), std::vector<float>(36, 1.f));
  EXPECT_EQ(keysWithDepth(withDepth), 1u);
  EXPECT_EQ(keysWithDepth(s), 0u);
  EXPECT_THROW(checkStoreExtension("x.npy"), Error);
}

}  // namespace
}  // namespace winnav::features
