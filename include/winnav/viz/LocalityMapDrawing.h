#pragma once
/// Picture of one Locality Map (knowledge/LocalityMap.h).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "winnav/knowledge/LocalityMap.h"

namespace winnav::viz {

/// The heading in a picture's title, in the unit every command takes it in: "heading 0.52 rad".
std::string headingCaption(double radians);

/// Draws a locality map as coloured cells (localityCellColour, RoomColours.h; agent at the
/// centre, an arrow for "ahead"), with a legend of the room types present, into an RGB PNG;
/// when `planPng` is given it is placed to the left. Throws Error naming the file on failure.
void drawLocalityMap(const std::vector<int8_t>& cells, const knowledge::LocalityMapConfig& config,
                     const std::string& title, const std::filesystem::path& png,
                     const std::filesystem::path& planPng = {});

}  // namespace winnav::viz
