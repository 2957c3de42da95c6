#include "winnav/io/Episodes.h"

#include <unordered_set>

#include "winnav/core/Error.h"
#include "winnav/io/JsonReader.h"

namespace winnav::io {

Task parseTask(const std::string& name) {
  if (name == "r2r" || name == "R2R") return Task::kR2R;
  if (name == "reverie" || name == "REVERIE") return Task::kReverie;
  fail("unknown task '", name, "' (expected r2r or reverie)");
}

const char* taskName(Task task) { return task == Task::kR2R ? "r2r" : "reverie"; }

namespace {

// Fields both formats share.
void readCommon(const Json& entry, const JsonWhere& at, EpisodeRecord& ep) {
  ep.scan = asString(requireField(entry, "scan", at), at.field("scan"));
  WINNAV_CHECK(!ep.scan.empty(), at.str(), ": field 'scan' is empty");
  const JsonWhere pathAt = at.field("path");
  const Json& path = asArray(requireField(entry, "path", at), pathAt);
  WINNAV_CHECK(!path.empty(), pathAt.str(), ": path is empty");
  for (size_t k = 0; k < path.size(); ++k) {
    ep.path.push_back(path[k].is_string() ? path[k].get<std::string>() : asString(path[k], pathAt.element(k)));
  }
  ep.headingRad = asFiniteNumber(requireField(entry, "heading", at), at.field("heading"));
  const JsonWhere instrAt = at.field("instructions");
  const Json& instr = asArray(requireField(entry, "instructions", at), instrAt);
  WINNAV_CHECK(!instr.empty(), instrAt.str(), ": no instructions");
  for (size_t k = 0; k < instr.size(); ++k) {
    ep.instructions.push_back(asString(instr[k], instrAt.element(k)));
  }
}

template <typename ReadEntry>
std::vector<EpisodeRecord> loadList(const std::filesystem::path& file, ReadEntry readEntry) {
  const Json doc = readJsonFile(file);
  const JsonWhere where(file.string());
  asArray(doc, where);
  std::vector<EpisodeRecord> episodes(doc.size());
  std::unordered_set<std::string> ids;
  for (size_t i = 0; i < doc.size(); ++i) {
    const JsonWhere at = where.entry(i);
    asObject(doc[i], at);
    readCommon(doc[i], at, episodes[i]);
    readEntry(doc[i], at, episodes[i]);
    WINNAV_CHECK(ids.insert(episodes[i].id).second, at.str(), ": duplicate id '", episodes[i].id,
                 "'");
  }
  return episodes;
}

}  // namespace

std::vector<EpisodeRecord> loadR2R(const std::filesystem::path& file) {
  return loadList(file, [](const Json& entry, const JsonWhere& at, EpisodeRecord& ep) {
    WINNAV_CHECK(!entry.contains("objId"), at.field("objId").str(),
                 ": an R2R entry has no goal object (a REVERIE file? read it as --task reverie)");
    ep.pathId = asInt(requireField(entry, "path_id", at), at.field("path_id"));
    ep.id = std::to_string(ep.pathId);
    if (entry.contains("distance")) {
      ep.distanceM = asFiniteNumber(entry["distance"], at.field("distance"));
      WINNAV_CHECK(*ep.distanceM >= 0, at.str(), ": field 'distance' is negative: ", *ep.distanceM);
    }
  });
}

std::vector<EpisodeRecord> loadReverie(const std::filesystem::path& file) {
  return loadList(file, [](const Json& entry, const JsonWhere& at, EpisodeRecord& ep) {
    WINNAV_CHECK(entry.contains("id") || entry.contains("objId") || !entry.contains("path_id"), at.str(),
                 ": no field 'id' (\"<path_id>_<objId>\"), but a 'path_id': an R2R file? read it as --task r2r");
    ep.id = asString(requireField(entry, "id", at), at.field("id"));
    WINNAV_CHECK(!ep.id.empty(), at.str(), ": field 'id' is empty");
    if (entry.contains("path_id")) ep.pathId = asInt(entry["path_id"], at.field("path_id"));
    if (entry.contains("objId")) ep.objId = asInt(entry["objId"], at.field("objId"));
    if (ep.pathId >= 0 && ep.objId) {
      const std::string expected = std::to_string(ep.pathId) + "_" + std::to_string(*ep.objId);
      WINNAV_CHECK(ep.id == expected, at.str(), ": field 'id' is '", ep.id,
                   "' but path_id and objId give '", expected, "'");
    }
  });
}

std::vector<EpisodeRecord> loadEpisodes(Task task, const std::filesystem::path& file) {
  return task == Task::kR2R ? loadR2R(file) : loadReverie(file);
}

}  // namespace winnav::io
