#include "winnav/knowledge/Adjacency.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"
#include "winnav/io/DatasetPaths.h"
#include "winnav/io/Episodes.h"
#include "winnav/io/JsonReader.h"

namespace winnav::knowledge {

namespace {

constexpr size_t kCells = static_cast<size_t>(kNumRoomTypes) * kNumRoomTypes;

std::vector<std::string> regionCodes() {
  const auto& codes = roomTypeCodes();
  return {codes.begin(), codes.end()};
}

std::vector<int64_t>& mutableMatrix(AdjacencyMatrices& m, AdjacencyKind kind) {
  return const_cast<std::vector<int64_t>&>(m.matrix(kind));
}

void addPair(std::vector<int64_t>& mat, int32_t i, int32_t j) {
  ++mat[static_cast<size_t>(i) * kNumRoomTypes + j];
  if (i != j) ++mat[static_cast<size_t>(j) * kNumRoomTypes + i];
}

}  // namespace

const char* adjacencyKindName(AdjacencyKind kind) {
  switch (kind) {
    case AdjacencyKind::kConnected:
      return "connected";
    case AdjacencyKind::kNavigable:
      return "navigable";
    case AdjacencyKind::kVisible:
      return "visible";
  }
  return "?";
}

const std::vector<int64_t>& AdjacencyMatrices::matrix(AdjacencyKind kind) const {
  switch (kind) {
    case AdjacencyKind::kConnected:
      return connected;
    case AdjacencyKind::kNavigable:
      return navigable;
    case AdjacencyKind::kVisible:
      return visible;
  }
  return connected;
}

AdjacencyMatrices adjacencyFromKnowledge(const KnowledgeSet& knowledge,
                                         const std::set<std::string>& scans) {
  AdjacencyMatrices m;
  m.codes = regionCodes();
  m.connected.assign(kCells, 0);
  m.navigable.assign(kCells, 0);
  m.visible.assign(kCells, 0);
  m.rooms.assign(kNumRoomTypes, 0);
  for (const SceneKnowledge& s : knowledge.scans) {
    if (!scans.empty() && scans.count(s.scan) == 0) continue;
    ++m.numScans;
    std::vector<int32_t> type(s.rooms.size());
    for (size_t r = 0; r < s.rooms.size(); ++r) {
      type[r] = winnav::roomTypeIndex(s.rooms[r].type);
      WINNAV_CHECK(type[r] != kNoRoomType, "knowledge of scan '", s.scan, "': room ", r,
                   " has unknown type '", s.rooms[r].type, "'");
      ++m.rooms[type[r]];
    }
    for (const KnowledgeRelation& rel : s.relations) {
      WINNAV_CHECK(
          rel.a >= 0 && rel.b >= 0 && static_cast<size_t>(std::max(rel.a, rel.b)) < s.rooms.size(),
          "knowledge of scan '", s.scan, "': relation (", rel.a, ", ", rel.b,
          ") names a missing room");
      const int32_t i = type[rel.a], j = type[rel.b];
      if (rel.connected) addPair(m.connected, i, j);
      if (rel.navigable) addPair(m.navigable, i, j);
      if (rel.visible) addPair(m.visible, i, j);
    }
  }
  return m;
}

std::set<std::string> trainScans(const std::filesystem::path& root) {
  const io::DatasetPaths paths = io::DatasetPaths::open(root);
  std::set<std::string> scans;
  for (const io::EpisodeRecord& ep : io::loadR2R(paths.episodes(io::Task::kR2R, "train")))
    scans.insert(ep.scan);
  return scans;
}

void writeAdjacency(const AdjacencyMatrices& m, const std::filesystem::path& file) {
  WINNAV_CHECK(m.codes.size() == static_cast<size_t>(kNumRoomTypes) &&
                   m.rooms.size() == m.codes.size() && m.connected.size() == kCells &&
                   m.navigable.size() == kCells && m.visible.size() == kCells,
               file.string(), ": adjacency matrices have the wrong size");
  io::Json names = io::Json::array();
  for (const std::string& c : m.codes) names.push_back(roomTypeName(c));
  io::Json doc = {
      {"codes", m.codes}, {"names", names}, {"numScans", m.numScans}, {"rooms", m.rooms}};
  for (AdjacencyKind kind : allAdjacencyKinds()) {
    io::Json rows = io::Json::array();
    const std::vector<int64_t>& mat = m.matrix(kind);
    for (int32_t i = 0; i < kNumRoomTypes; ++i) {
      rows.push_back(std::vector<int64_t>(mat.begin() + i * kNumRoomTypes,
                                          mat.begin() + (i + 1) * kNumRoomTypes));
    }
    doc[adjacencyKindName(kind)] = rows;
  }
  writeFileAtomically(file, doc.dump(1) + '\n');
}

AdjacencyMatrices readAdjacency(const std::filesystem::path& file) {
  const io::Json doc = io::readJsonFile(file);
  const io::JsonWhere where(file.string());
  io::asObject(doc, where);
  AdjacencyMatrices m;
  const io::JsonWhere codesAt = where.field("codes");
  const io::Json& codes =
      io::asArray(io::requireField(doc, "codes", where), codesAt, kNumRoomTypes);
  const std::vector<std::string> expected = regionCodes();
  for (size_t i = 0; i < codes.size(); ++i) {
    m.codes.push_back(io::asString(codes[i], codesAt.element(i)));
    WINNAV_CHECK(m.codes.back() == expected[i], codesAt.element(i).str(), ": expected '",
                 expected[i], "', got '", m.codes.back(), "'");
  }
  m.numScans = static_cast<int32_t>(
      io::asInt(io::requireField(doc, "numScans", where), where.field("numScans")));
  WINNAV_CHECK(m.numScans >= 0, where.field("numScans").str(), ": negative");
  const io::JsonWhere roomsAt = where.field("rooms");
  const io::Json& rooms =
      io::asArray(io::requireField(doc, "rooms", where), roomsAt, kNumRoomTypes);
  for (size_t i = 0; i < rooms.size(); ++i) {
    m.rooms.push_back(io::asInt(rooms[i], roomsAt.element(i)));
    WINNAV_CHECK(m.rooms.back() >= 0, roomsAt.element(i).str(), ": negative count");
  }
  for (AdjacencyKind kind : allAdjacencyKinds()) {
    const std::string name = adjacencyKindName(kind);
    const io::JsonWhere at = where.field(name);
    const io::Json& rows = io::asArray(io::requireField(doc, name, where), at, kNumRoomTypes);
    std::vector<int64_t>& mat = mutableMatrix(m, kind);
    for (size_t i = 0; i < rows.size(); ++i) {
      const io::Json& row = io::asArray(rows[i], at.element(i), kNumRoomTypes);
      for (size_t j = 0; j < row.size(); ++j) {
        mat.push_back(io::asInt(row[j], at.element(i).element(j)));
        WINNAV_CHECK(mat.back() >= 0, at.element(i).element(j).str(), ": negative count");
      }
    }
    for (int32_t i = 0; i < kNumRoomTypes; ++i) {
      for (int32_t j = 0; j < i; ++j) {
        WINNAV_CHECK(mat[i * kNumRoomTypes + j] == mat[j * kNumRoomTypes + i],
                     at.element(i).element(j).str(), ": matrix is not symmetric (",
                     mat[i * kNumRoomTypes + j], " vs ", mat[j * kNumRoomTypes + i], ")");
      }
    }
  }
  return m;
}

std::vector<double> conditionalMatrix(const AdjacencyMatrices& m, AdjacencyKind kind) {
  const std::vector<int64_t>& mat = m.matrix(kind);
  WINNAV_CHECK(mat.size() == kCells, "adjacency matrix '", adjacencyKindName(kind),
               "' has the wrong size");
  std::vector<double> p(kCells, 0.0);
  for (int32_t i = 0; i < kNumRoomTypes; ++i) {
    double sum = 0;
    for (int32_t j = 0; j < kNumRoomTypes; ++j) {
      sum += static_cast<double>(mat[i * kNumRoomTypes + j]) * (i == j ? 2.0 : 1.0);
    }
    if (sum <= 0) continue;
    for (int32_t j = 0; j < kNumRoomTypes; ++j) {
      p[i * kNumRoomTypes + j] =
          static_cast<double>(mat[i * kNumRoomTypes + j]) * (i == j ? 2.0 : 1.0) / sum;
    }
  }
  return p;
}

}  // namespace winnav::knowledge
