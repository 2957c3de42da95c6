#pragma once
/// The colours viz gives room types, in one place. The plan and the locality map do not share
/// a table: each keeps the colours it has always drawn (pictures stay byte-identical), so the
/// two tables sit here side by side.
#include <array>
#include <cstdint>
#include <string>

namespace winnav::viz {

/// An 8-bit colour, red, green, blue.
using Rgb = std::array<uint8_t, 3>;

/// Fill of a room of region code `code` in the top-down plan (PlanDrawing.h): a pastel per
/// code "a" … "z"; any other code (the rare "B", "C", "D", "S", "Z" and unknown ones) a stable
/// pastel hashed from its characters.
Rgb planRoomColour(const std::string& code);

/// Colour of a locality-map cell (LocalityMapDrawing.h): dark grey for kCellNone (wall or
/// outside), light grey for kCellUnknown, else a hue stepped by the room-type index.
Rgb localityCellColour(int8_t cell);

}  // namespace winnav::viz
