#include "winnav/viz/RoomColours.h"

#include <map>

#include "winnav/core/RoomTypes.h"
#include "winnav/knowledge/LocalityMap.h"

namespace winnav::viz {

Rgb planRoomColour(const std::string& code) {
  static const std::map<std::string, Rgb> colours = {
      {"a", {170, 215, 235}}, {"b", {250, 215, 170}}, {"c", {215, 200, 185}},
      {"d", {245, 190, 160}}, {"e", {225, 225, 180}}, {"f", {200, 230, 170}},
      {"g", {185, 185, 205}}, {"h", {235, 235, 220}}, {"i", {210, 190, 230}},
      {"j", {180, 220, 220}}, {"k", {250, 235, 150}}, {"l", {180, 225, 190}},
      {"m", {200, 200, 240}}, {"n", {230, 200, 220}}, {"o", {200, 215, 250}},
      {"p", {215, 235, 200}}, {"r", {240, 180, 200}}, {"s", {205, 195, 175}},
      {"t", {160, 205, 225}}, {"u", {200, 200, 175}}, {"v", {225, 210, 250}},
      {"w", {250, 200, 190}}, {"x", {190, 235, 180}}, {"y", {210, 240, 210}},
      {"z", {230, 225, 215}}};
  const auto it = colours.find(code);
  if (it != colours.end()) return it->second;
  // Other codes: a stable pastel from the code's characters (FNV-1a).
  uint32_t h = 2166136261u;
  for (char c : code) h = (h ^ static_cast<uint8_t>(c)) * 16777619u;
  return {static_cast<uint8_t>(170 + h % 80), static_cast<uint8_t>(170 + (h >> 8) % 80),
          static_cast<uint8_t>(170 + (h >> 16) % 80)};
}

Rgb localityCellColour(int8_t cell) {
  if (cell == knowledge::kCellNone) return {60, 60, 60};
  if (cell >= 0 && cell < kNumRoomTypes) return planRoomColour(roomTypeCodes()[static_cast<size_t>(cell)]);
  return {140, 140, 140};  // kCellUnknown and anything else: no room type known
}

}  // namespace winnav::viz
