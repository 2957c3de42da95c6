#include "winnav/knowledge/Knowledge.h"

#include <fstream>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/Error.h"

namespace winnav::knowledge {

void writeKnowledge(const KnowledgeSet& set, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  WINNAV_CHECK(!ec, dir.string(), ": cannot create folder: ", ec.message());
  io::Json scans = io::Json::array();
  for (const SceneKnowledge& s : set.scans) {
    io::Json rooms = io::Json::array(), relations = io::Json::array();
    for (const KnowledgeRoom& r : s.rooms) {
      rooms.push_back({{"id", r.id}, {"viewpoint", r.summaryViewpoint}, {"type", r.type},
                       {"position", {r.x, r.y, r.z}}, {"region", r.regionIndex}});
    }
    for (const KnowledgeRelation& r : s.relations) {
      relations.push_back({{"rooms", {r.a, r.b}}, {"connected", r.connected}, {"navigable", r.navigable},
                           {"visible", r.visible}, {"geodesic", r.geodesicM}, {"bearing", r.bearingRad}});
    }
    scans.push_back({{"scan", s.scan}, {"rooms", rooms}, {"relations", relations}});
  }
  writeFileAtomically(dir / "knowledge.json",
                      io::Json{{"source", set.source}, {"parameters", set.parameters}, {"scans", scans}}.dump(1) + '\n');
}

KnowledgeSet readKnowledge(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "knowledge.json";
  const io::Json doc = io::readJsonFile(file);
  const io::JsonWhere where(file.string());
  KnowledgeSet set;
  set.source = io::asString(io::requireField(doc, "source", where), where.field("source"));
  set.parameters = io::asObject(io::requireField(doc, "parameters", where), where.field("parameters"));
  const io::JsonWhere scansAt = where.field("scans");
  const io::Json& scans = io::asArray(io::requireField(doc, "scans", where), scansAt);
  for (size_t i = 0; i < scans.size(); ++i) {
    const io::JsonWhere at = scansAt.element(i);
    SceneKnowledge s;
    s.scan = io::asString(io::requireField(scans[i], "scan", at), at.field("scan"));
    const io::JsonWhere roomsAt = at.field("rooms");
    const io::Json& rooms = io::asArray(io::requireField(scans[i], "rooms", at), roomsAt);
    for (size_t k = 0; k < rooms.size(); ++k) {
      const io::JsonWhere rAt = roomsAt.element(k);
      KnowledgeRoom r;
      r.id = static_cast<int32_t>(io::asInt(io::requireField(rooms[k], "id", rAt), rAt.field("id")));
      WINNAV_CHECK(r.id == static_cast<int32_t>(k), rAt.field("id").str(), ": must equal its index ", k);
      r.summaryViewpoint = io::asString(io::requireField(rooms[k], "viewpoint", rAt), rAt.field("viewpoint"));
      r.type = io::asString(io::requireField(rooms[k], "type", rAt), rAt.field("type"));
      const io::Json& p = io::asArray(io::requireField(rooms[k], "position", rAt), rAt.field("position"), 3);
      r.x = io::asFiniteNumber(p[0], rAt.field("position").element(0));
      r.y = io::asFiniteNumber(p[1], rAt.field("position").element(1));
      r.z = io::asFiniteNumber(p[2], rAt.field("position").element(2));
      r.regionIndex = static_cast<int32_t>(io::asInt(io::requireField(rooms[k], "region", rAt), rAt.field("region")));
      s.rooms.push_back(r);
    }
    const io::JsonWhere relAt = at.field("relations");
    const io::Json& rels = io::asArray(io::requireField(scans[i], "relations", at), relAt);
    for (size_t k = 0; k < rels.size(); ++k) {
      const io::JsonWhere rAt = relAt.element(k);
      KnowledgeRelation r;
      const io::Json& ab = io::asArray(io::requireField(rels[k], "rooms", rAt), rAt.field("rooms"), 2);
      r.a = static_cast<int32_t>(io::asInt(ab[0], rAt.field("rooms").element(0)));
      r.b = static_cast<int32_t>(io::asInt(ab[1], rAt.field("rooms").element(1)));
      WINNAV_CHECK(r.a >= 0 && r.a < r.b && r.b < static_cast<int32_t>(s.rooms.size()), rAt.field("rooms").str(),
                   ": need 0 <= a < b < ", s.rooms.size(), ", got ", r.a, ", ", r.b);
      r.connected = io::asBool(io::requireField(rels[k], "connected", rAt), rAt.field("connected"));
      r.navigable = io::asBool(io::requireField(rels[k], "navigable", rAt), rAt.field("navigable"));
      r.visible = io::asBool(io::requireField(rels[k], "visible", rAt), rAt.field("visible"));
      r.geodesicM = io::asFiniteNumber(io::requireField(rels[k], "geodesic", rAt), rAt.field("geodesic"));
      r.bearingRad = io::asFiniteNumber(io::requireField(rels[k], "bearing", rAt), rAt.field("bearing"));
      s.relations.push_back(r);
    }
    set.scans.push_back(std::move(s));
  }
  return set;
}

}  // namespace winnav::knowledge
