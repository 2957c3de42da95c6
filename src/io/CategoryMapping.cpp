#include "winnav/io/CategoryMapping.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <vector>

#include "winnav/core/BoundedRead.h"
#include "winnav/core/Error.h"
#include "winnav/core/RoomTypes.h"

namespace winnav::io {
namespace {

std::vector<std::string> tabCells(const std::string& text) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream stream(text);
  while (std::getline(stream, cell, '\t')) cells.push_back(cell);
  if (!text.empty() && text.back() == '\t') cells.emplace_back();
  for (std::string& c : cells) {
    if (!c.empty() && c.back() == '\r') c.pop_back();
  }
  return cells;
}

}  // namespace

CategoryMapping CategoryMapping::load(const std::filesystem::path& file) {
  std::ifstream in(file);
  WINNAV_CHECK(in.good(), file.string(), ": cannot open the raw → mpcat40 category mapping");
  std::string line;
  WINNAV_CHECK(getLineBounded(in, line, file.string(), 1), file.string(), ": empty file");
  const std::vector<std::string> header = tabCells(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    WINNAV_CHECK(it != header.end(), file.string(), ": header lacks the column '", name, "'");
    return static_cast<size_t>(it - header.begin());
  };
  const size_t rawCol = column("raw_category"), indexCol = column("mpcat40index"), nameCol = column("mpcat40");
  CategoryMapping mapping;
  int64_t lineNo = 1;
  while (getLineBounded(in, line, file.string(), static_cast<size_t>(lineNo) + 1)) {
    ++lineNo;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = tabCells(line);
    const size_t needed = std::max({rawCol, indexCol, nameCol}) + 1;
    WINNAV_CHECK(cells.size() >= needed, file.string(), ": line ", lineNo, ": expected at least ", needed,
                 " columns, got ", cells.size());
    const int32_t index = mpcat40Index(cells[nameCol]);
    WINNAV_CHECK(index >= 0, file.string(), ": line ", lineNo, ": column 'mpcat40': unknown category '",
                 cells[nameCol], "'");
    WINNAV_CHECK(cells[indexCol] == std::to_string(index), file.string(), ": line ", lineNo,
                 ": column 'mpcat40index': '", cells[indexCol], "' disagrees with category '", cells[nameCol],
                 "' (index ", index, ")");
    mapping.index_[cells[rawCol]] = index;
  }
  return mapping;
}

int32_t CategoryMapping::find(const std::string& rawName) const {
  std::string spaced = rawName;
  std::replace(spaced.begin(), spaced.end(), '#', ' ');
  auto it = index_.find(spaced);
  if (it == index_.end()) it = index_.find(rawName);
  return it == index_.end() ? -1 : it->second;
}

}  // namespace winnav::io
