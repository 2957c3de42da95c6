#pragma once
/// Loaders for REVERIE object annotations: per-viewpoint BBox files
/// (`REVERIE/BBox/<scan>_<viewpoint>.json`: {viewpoint: {objId: {name, visible_pos[], bbox2d[]}}})
/// and `REVERIE/objpos.json` ({scan: {objId: [x, y, z]}}).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

namespace winnav::io {

/// One object as annotated around one viewpoint.
struct BBoxObject {
  int64_t objId = -1;
  std::string name;                           ///< raw Matterport3D category ("bath#cabinet")
  std::vector<int8_t> visibleViews;           ///< view indices 0..35 that see the object
  std::vector<std::array<float, 4>> boxesPx;  ///< [x, y, w, h] per visible view, 640x480
};

/// The objects of one BBox file.
struct ViewpointObjects {
  std::string scan;
  std::string viewpoint;
  std::vector<BBoxObject> objects;  ///< in file order
};

/// Loads one BBox file; scan and viewpoint come from the file name `<scan>_<viewpoint>.json`
/// and the single top-level key must equal that viewpoint. Throws Error naming file, object
/// and field (view index out of 0..35, bbox2d count != visible_pos count, ...).
ViewpointObjects loadBBoxFile(const std::filesystem::path& file);

/// BBox files of the given scans (all when `scans` is empty), loaded in parallel. Result is
/// sorted by (scan, viewpoint).
std::vector<ViewpointObjects> loadBBoxDir(const std::filesystem::path& dir,
                                          const std::vector<std::string>& scans);

/// scan → objId → world position [x, y, z] in metres.
using ObjectPositions =
    std::unordered_map<std::string, std::unordered_map<int64_t, std::array<double, 3>>>;

/// Loads objpos.json. Throws Error naming scan, object and field.
ObjectPositions loadObjectPositions(const std::filesystem::path& file);

}  // namespace winnav::io
