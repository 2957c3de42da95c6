#include "winnav/io/Connectivity.h"

#include <cmath>
#include <fstream>
#include <unordered_map>
#include <unordered_set>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/BoundedRead.h"
#include "winnav/core/Error.h"
#include "winnav/io/JsonReader.h"

namespace winnav::io {
namespace {

std::string scanFromFileName(const std::filesystem::path& file) {
  const std::string stem = file.filename().string();
  const std::string suffix = "_connectivity.json";
  WINNAV_CHECK(stem.size() > suffix.size() &&
                   stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0,
               file.string(), ": file name must be <scan>_connectivity.json");
  return stem.substr(0, stem.size() - suffix.size());
}

std::vector<uint8_t> readFlags(const Json& entry, const char* key, size_t count,
                               const JsonWhere& where) {
  const JsonWhere at = where.field(key);
  const Json& array = asArray(requireField(entry, key, where), at, static_cast<int64_t>(count));
  std::vector<uint8_t> flags(count);
  // The checked path (which names the element) only for a value that is not a boolean: building
  // the name of each of the N² flags cost more than parsing the file.
  for (size_t j = 0; j < count; ++j) {
    const Json& v = array[j];
    flags[j] = (v.is_boolean() ? v.get<bool>() : asBool(v, at.element(j))) ? 1 : 0;
  }
  return flags;
}

}  // namespace

ScanConnectivity loadConnectivity(const std::filesystem::path& file) {
  ScanConnectivity result;
  result.scan = scanFromFileName(file);
  const Json doc = readJsonFile(file);
  const JsonWhere where(file.string());
  asArray(doc, where);
  WINNAV_CHECK(!doc.empty(), file.string(), ": no viewpoints");
  const size_t count = doc.size();
  result.viewpoints.resize(count);
  std::unordered_set<std::string> seen;
  for (size_t i = 0; i < count; ++i) {
    const Json& entry = doc[i];
    const JsonWhere at = where.entry(i);
    asObject(entry, at);
    ViewpointRecord& vp = result.viewpoints[i];
    vp.id = asString(requireField(entry, "image_id", at), at.field("image_id"));
    WINNAV_CHECK(!vp.id.empty(), at.str(), ": field 'image_id' is empty");
    WINNAV_CHECK(seen.insert(vp.id).second, at.str(), ": field 'image_id': duplicate id '", vp.id,
                 "'");
    const JsonWhere poseAt = at.field("pose");
    const Json& pose = asArray(requireField(entry, "pose", at), poseAt, 16);
    for (size_t k = 0; k < 16; ++k) vp.pose[k] = asFiniteNumber(pose[k], poseAt.element(k));
    const bool homogeneous = std::abs(vp.pose[12]) < 1e-6 && std::abs(vp.pose[13]) < 1e-6 &&
                             std::abs(vp.pose[14]) < 1e-6 && std::abs(vp.pose[15] - 1) < 1e-6;
    WINNAV_CHECK(homogeneous, poseAt.str(), ": last row must be [0, 0, 0, 1], got [", vp.pose[12],
                 ", ", vp.pose[13], ", ", vp.pose[14], ", ", vp.pose[15], "]");
    vp.included = asBool(requireField(entry, "included", at), at.field("included"));
    vp.visible = readFlags(entry, "visible", count, at);
    vp.unobstructed = readFlags(entry, "unobstructed", count, at);
    vp.heightM = asFiniteNumber(requireField(entry, "height", at), at.field("height"));
    WINNAV_CHECK(!vp.unobstructed[i], at.str(), ": field 'unobstructed'[", i, "]: viewpoint '",
                 vp.id, "' is unobstructed to itself");
  }
  for (size_t i = 0; i < count; ++i) {
    for (size_t j = i + 1; j < count; ++j) {
      WINNAV_CHECK(result.viewpoints[i].unobstructed[j] == result.viewpoints[j].unobstructed[i],
                   file.string(), ": entry ", i, " ('", result.viewpoints[i].id,
                   "'): field 'unobstructed'[", j, "] is ",
                   result.viewpoints[i].unobstructed[j] ? "true" : "false", " but entry ", j, " ('",
                   result.viewpoints[j].id, "') has unobstructed[", i, "] ",
                   result.viewpoints[j].unobstructed[i] ? "true" : "false",
                   " (the graph must be symmetric)");
    }
  }
  return result;
}

void writeConnectivity(const ScanConnectivity& scan, const std::filesystem::path& file) {
  Json doc = Json::array();
  for (const ViewpointRecord& vp : scan.viewpoints) {
    Json visible = Json::array(), unobstructed = Json::array();
    for (const uint8_t v : vp.visible) visible.push_back(v != 0);
    for (const uint8_t u : vp.unobstructed) unobstructed.push_back(u != 0);
    doc.push_back({{"image_id", vp.id},
                   {"pose", vp.pose},
                   {"included", vp.included},
                   {"visible", std::move(visible)},
                   {"unobstructed", std::move(unobstructed)},
                   {"height", vp.heightM}});
  }
  writeFileAtomically(file, doc.dump() + '\n');
}

std::vector<std::string> loadScanList(const std::filesystem::path& file) {
  std::ifstream in(file);
  WINNAV_CHECK(in.good(), file.string(), ": cannot open file");
  std::vector<std::string> scans;
  std::unordered_set<std::string> seen;
  std::string line;
  size_t lineNo = 0;
  while (getLineBounded(in, line, file.string(), lineNo + 1)) {
    ++lineNo;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty()) continue;
    WINNAV_CHECK(seen.insert(line).second, file.string(), ": line ", lineNo, ": duplicate scan '",
                 line, "'");
    scans.push_back(line);
  }
  WINNAV_CHECK(!scans.empty(), file.string(), ": no scans listed");
  return scans;
}

}  // namespace winnav::io
