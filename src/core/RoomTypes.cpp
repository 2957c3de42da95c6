#include "winnav/core/RoomTypes.h"

#include <algorithm>

namespace winnav {

namespace {

struct RoomType {
  const char* code;
  const char* name;
};

// label2index order of the Matterport3D region codes.
constexpr RoomType kRoomTypes[kNumRoomTypes] = {
    {"a", "bathroom"},     {"b", "bedroom"},      {"c", "closet"},       {"d", "dining room"},
    {"e", "entryway"},     {"f", "family room"},  {"g", "garage"},       {"h", "hallway"},
    {"i", "library"},      {"j", "laundry room"}, {"k", "kitchen"},      {"l", "living room"},
    {"m", "meeting room"}, {"n", "lounge"},       {"o", "office"},       {"p", "porch"},
    {"r", "game room"},    {"s", "stairs"},       {"t", "toilet"},       {"u", "utility room"},
    {"v", "tv room"},      {"w", "gym"},          {"x", "outdoor area"}, {"y", "balcony"},
    {"z", "room"},         {"B", "bar"},          {"C", "classroom"},    {"D", "dining booth"},
    {"S", "spa"},          {"Z", "junk"}};

const std::array<std::string, kNumRoomTypes>& roomTypeNames() {
  static const std::array<std::string, kNumRoomTypes> names = [] {
    std::array<std::string, kNumRoomTypes> n;
    for (size_t i = 0; i < n.size(); ++i) n[i] = kRoomTypes[i].name;
    return n;
  }();
  return names;
}

}  // namespace

const std::array<std::string, kNumRoomTypes>& roomTypeCodes() {
  static const std::array<std::string, kNumRoomTypes> codes = [] {
    std::array<std::string, kNumRoomTypes> c;
    for (size_t i = 0; i < c.size(); ++i) c[i] = kRoomTypes[i].code;
    return c;
  }();
  return codes;
}

int32_t roomTypeIndex(const std::string& code) {
  const auto& codes = roomTypeCodes();
  const auto it = std::find(codes.begin(), codes.end(), code);
  return it == codes.end() ? kNoRoomType : static_cast<int32_t>(it - codes.begin());
}

const std::string& roomTypeName(const std::string& code) {
  const int32_t i = roomTypeIndex(code);
  return i == kNoRoomType ? code : roomTypeNames()[static_cast<size_t>(i)];
}

const std::string& roomTypeNameAt(int32_t index) {
  static const std::string kNone = "none", kUnknown = "?";
  if (index == kNumRoomTypes) return kNone;
  if (index < 0 || index > kNumRoomTypes) return kUnknown;
  return roomTypeNames()[static_cast<size_t>(index)];
}

const std::array<std::string, kNumObjectCategories>& mpcat40Names() {
  static const std::array<std::string, kNumObjectCategories> names = {
      "void",     "wall",      "floor",    "chair",         "door",       "table",
      "picture",  "cabinet",   "cushion",  "window",        "sofa",       "bed",
      "curtain",  "chest_of_drawers",      "plant",         "sink",       "stairs",
      "ceiling",  "toilet",    "stool",    "towel",         "mirror",     "tv_monitor",
      "shower",   "column",    "bathtub",  "counter",       "fireplace",  "lighting",
      "beam",     "railing",   "shelving", "blinds",        "gym_equipment", "seating",
      "board_panel", "furniture", "appliances", "clothes",  "objects",    "misc",
      "unlabeled"};
  return names;
}

int32_t mpcat40Index(const std::string& name) {
  const auto& names = mpcat40Names();
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int32_t>(it - names.begin());
}

}  // namespace winnav
