#pragma once
/// Loader for Matterport3D navigation graphs (`connectivity/<scan>_connectivity.json`): a JSON
/// list of {image_id, pose[16], included, visible[N], unobstructed[N], height}.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace winnav::io {

/// One panorama of a scan, as stored in the connectivity file.
struct ViewpointRecord {
  std::string id;
  /// Row-major 4x4 camera-to-world pose; z up, metres. Position = pose[3], pose[7], pose[11].
  std::array<double, 16> pose{};
  bool included = false;
  std::vector<uint8_t> visible;       ///< [N] line of sight to every viewpoint of the scan
  std::vector<uint8_t> unobstructed;  ///< [N] navigable straight line to every viewpoint
  double heightM = 0;                 ///< camera height above the floor

  std::array<double, 3> position() const { return {pose[3], pose[7], pose[11]}; }
};

/// All viewpoints of one scan, in file order (the order `visible`/`unobstructed` index).
struct ScanConnectivity {
  std::string scan;
  std::vector<ViewpointRecord> viewpoints;
};

/// Loads and validates one connectivity file. The scan id is taken from the file name
/// (`<scan>_connectivity.json`). Throws Error naming the file, the entry and the field for any
/// malformed, wrongly typed or inconsistent content: duplicate ids, pose not 16 finite numbers
/// or not rigid-homogeneous, vectors of the wrong length, a viewpoint unobstructed to itself,
/// asymmetric `unobstructed`.
ScanConnectivity loadConnectivity(const std::filesystem::path& file);

/// Writes a scan in the Matterport3D connectivity format (one JSON list). Throws Error naming
/// the file when it cannot be written.
void writeConnectivity(const ScanConnectivity& scan, const std::filesystem::path& file);

/// Reads `scans.txt`: one scan id per line (blank lines ignored). Throws on duplicates.
std::vector<std::string> loadScanList(const std::filesystem::path& file);

}  // namespace winnav::io
