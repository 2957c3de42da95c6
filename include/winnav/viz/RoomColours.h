#pragma once
/// The colours viz gives room types, in one place: a room type has the same colour in every
/// picture (the floor plan, the locality map, the map beside its plan).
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
/// outside), mid grey for kCellUnknown, else the plan's colour of the cell's room type.
Rgb localityCellColour(int8_t cell);

}  // namespace winnav::viz
