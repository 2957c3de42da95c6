#pragma once
/// Shared helpers of the winnav test suites: hand-built scans, temporary folders, the paths of
/// the checked-in test data and of the shared real data.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "winnav/core/Error.h"
#include "winnav/core/Paths.h"
#include "winnav/features/FeatureStore.h"
#include "winnav/io/Connectivity.h"

namespace winnav::test {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// tests/data in the source tree.
inline fs::path dataDir() { return fs::path(WINNAV_TEST_DATA_DIR); }

/// One viewpoint of a hand-built scan.
struct NodeSpec {
  std::string id;
  double x = 0, y = 0, z = 0;
  bool included = true;
};

/// A scan whose `unobstructed` is the symmetric closure of `edges` (record indices) and whose
/// `visible` equals it; poses are pure translations.
inline io::ScanConnectivity makeScan(const std::string& scan, const std::vector<NodeSpec>& nodes,
                                     const std::vector<std::pair<int, int>>& edges) {
  io::ScanConnectivity sc;
  sc.scan = scan;
  const size_t n = nodes.size();
  for (const NodeSpec& spec : nodes) {
    io::ViewpointRecord vp;
    vp.id = spec.id;
    vp.pose = {1, 0, 0, spec.x, 0, 1, 0, spec.y, 0, 0, 1, spec.z, 0, 0, 0, 1};
    vp.included = spec.included;
    vp.visible.assign(n, 0);
    vp.unobstructed.assign(n, 0);
    vp.heightM = 1.5;
    sc.viewpoints.push_back(vp);
  }
  for (const auto& [a, b] : edges) {
    sc.viewpoints[a].unobstructed[b] = sc.viewpoints[b].unobstructed[a] = 1;
    sc.viewpoints[a].visible[b] = sc.viewpoints[b].visible[a] = 1;
  }
  return sc;
}

/// Writes a ScanConnectivity in the Matterport3D JSON format.
inline std::string connectivityJson(const io::ScanConnectivity& sc) {
  std::ostringstream out;
  out.precision(17);
  out << "[";
  for (size_t i = 0; i < sc.viewpoints.size(); ++i) {
    const auto& vp = sc.viewpoints[i];
    out << (i ? ",\n" : "\n") << "{\"image_id\": \"" << vp.id << "\", \"pose\": [";
    for (size_t k = 0; k < 16; ++k) out << (k ? ", " : "") << vp.pose[k];
    out << "], \"included\": " << (vp.included ? "true" : "false") << ", \"visible\": [";
    for (size_t k = 0; k < vp.visible.size(); ++k) {
      out << (k ? ", " : "") << (vp.visible[k] ? "true" : "false");
    }
    out << "], \"unobstructed\": [";
    for (size_t k = 0; k < vp.unobstructed.size(); ++k) {
      out << (k ? ", " : "") << (vp.unobstructed[k] ? "true" : "false");
    }
    out << "], \"height\": " << vp.heightM << "}";
  }
  out << "\n]\n";
  return out.str();
}

inline void writeText(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << file;
}

/// Writes the HDF5 feature file `from` again as `to` without its depth summaries (a [36, D]
/// file as another codebase writes it).
inline void writeWithoutDepth(const fs::path& from, const fs::path& to) {
  const auto store = features::loadHdf5(from);
  features::InMemoryStore flat(store->dim());
  for (const std::string& k : store->keys()) {
    flat.put(k, std::vector<float>(store->features(k), store->features(k) + kNumViews * store->dim()));
  }
  features::writeHdf5(flat, to);
}

inline std::string readText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// A fresh, empty folder for one test; removed when the object goes out of scope.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "_" + info->name() : "t";
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
    path_ = fs::temp_directory_path() / ("winnav_test_" + std::to_string(::getpid()) + "_" +
                                         std::to_string(counter++) + "_" + name);
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// The message of the winnav::Error thrown by fn; fails the test (and returns "") when fn does
/// not throw one.
template <typename Fn>
std::string errorMessage(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected winnav::Error, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected winnav::Error, nothing was thrown";
  return "";
}

/// mp3d/ of the shared real data, or nullopt.
inline std::optional<fs::path> realDataRoot() {
  const auto dir = sharedDataDir();
  if (!dir) return std::nullopt;
  return *dir / "mp3d";
}

#define WINNAV_REQUIRE_REAL_DATA(root)                                                 \
  const auto root##_opt = ::winnav::test::realDataRoot();                              \
  if (!root##_opt) {                                                                   \
    GTEST_SKIP() << "shared data not found at ../shared/data; set WINNAV_SHARED_DATA"; \
  }                                                                                    \
  const ::std::filesystem::path root = *root##_opt

}  // namespace winnav::test
