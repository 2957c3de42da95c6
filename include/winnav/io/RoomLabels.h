#pragma once
/// Loader for `regions/vp2room_label.json`: the Matterport3D region label of every viewpoint.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

namespace winnav::io {

/// Room label of one viewpoint.
struct RoomLabel {
  std::string code;          ///< Matterport3D region code: "a" bathroom, "b" bedroom, ...
  int32_t labelIndex = -1;   ///< index of `code` in the file's label table
  int32_t regionIndex = -1;  ///< room instance inside its scan; -1: none (real data has some)
  std::array<double, 3> position{};  ///< metres, same frame as the connectivity poses
};

/// The whole file: the label table and scan → viewpoint → label.
struct RoomLabels {
  std::vector<std::string> codes;  ///< index → code ("a", "b", ...)
  std::vector<std::string> names;  ///< index → description
  std::unordered_map<std::string, std::unordered_map<std::string, RoomLabel>> scans;

  /// The label of (scan, viewpoint), or nullptr when the file has none.
  const RoomLabel* find(const std::string& scan, const std::string& viewpoint) const;
};

/// Loads and validates the file: every label code must be in label_info.label2index, the
/// stored label_index must agree with it, region_index must be an integer ≥ −1 and
/// position three finite numbers (numbers or numeric strings). Throws Error naming scan,
/// viewpoint and field.
RoomLabels loadRoomLabels(const std::filesystem::path& file);

}  // namespace winnav::io
