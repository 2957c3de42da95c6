#pragma once
/// The room-type vocabulary every module shares: the 30 Matterport3D region codes in
/// label2index order (the room part of the semantic features, the locality-map classes, the
/// adjacency matrices, the CNN's room head), their English names, and the 42 mpcat40 object
/// categories. The list is written here once; every other module asks these functions.
#include <array>
#include <cstdint>
#include <string>

namespace winnav {

/// Region codes "a" … "Z" (Matterport3D house segmentations, without "-" = no label).
constexpr int32_t kNumRoomTypes = 30;
/// The one sentinel for "not a room type" (unknown code, instruction naming no room).
constexpr int32_t kNoRoomType = -1;
/// mpcat40 indices 0..41 ("void" … "unlabeled").
constexpr int32_t kNumObjectCategories = 42;

/// The 30 region codes in label2index order ("a", "b", ..., "Z").
const std::array<std::string, kNumRoomTypes>& roomTypeCodes();
/// Index of a region code in label2index order ("a" → 0, ..., "Z" → 29), or kNoRoomType.
int32_t roomTypeIndex(const std::string& code);
/// English name of a region code ("b" → "bedroom"); the code itself when unknown.
const std::string& roomTypeName(const std::string& code);
/// English name of a room-type index; "none" for kNumRoomTypes (the locality map's extra
/// class), "?" for anything else out of range.
const std::string& roomTypeNameAt(int32_t index);

/// The 42 mpcat40 names in index order ("void", "wall", ..., "unlabeled").
const std::array<std::string, kNumObjectCategories>& mpcat40Names();
/// mpcat40 index of a category name, or −1 when unknown.
int32_t mpcat40Index(const std::string& name);

}  // namespace winnav
