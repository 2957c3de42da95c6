#pragma once
/// Pictures of the room adjacency matrices (knowledge/Adjacency.h), in the manner of the
/// paper's Fig. 2.
#include <filesystem>
#include <string>
#include <vector>

#include "winnav/knowledge/Adjacency.h"

namespace winnav::viz {

/// Heat-map PNG in the manner of the paper's Fig. 2: one panel per kind side by side, rows =
/// room type, columns = neighbour type, both labelled with English names, only types with
/// rooms, ordered by room count; cells coloured (viridis) by P(neighbour | room), a colour bar
/// with values; empty cells grey. Throws Error when the file cannot be written.
void drawAdjacencyHeatmap(
    const knowledge::AdjacencyMatrices& m, const std::string& title,
    const std::filesystem::path& png,
    const std::vector<knowledge::AdjacencyKind>& kinds = knowledge::allAdjacencyKinds());

/// Two data sets side by side (columns a, b; one row per kind), the same type order (types of
/// either, by their mean share of rooms) and one colour scale. Throws Error when the file
/// cannot be written.
void drawAdjacencyComparison(
    const knowledge::AdjacencyMatrices& a, const std::string& nameA,
    const knowledge::AdjacencyMatrices& b, const std::string& nameB,
    const std::filesystem::path& png,
    const std::vector<knowledge::AdjacencyKind>& kinds = knowledge::allAdjacencyKinds());

}  // namespace winnav::viz
