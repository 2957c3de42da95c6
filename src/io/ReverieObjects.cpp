#include "winnav/io/ReverieObjects.h"

#include <algorithm>
#include <mutex>

#include "winnav/core/Error.h"
#include "winnav/core/Parallel.h"
#include "winnav/io/JsonReader.h"

namespace winnav::io {
namespace {

int64_t parseObjId(const std::string& key, const JsonWhere& where) {
  size_t used = 0;
  int64_t id = -1;
  try {
    id = std::stoll(key, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  WINNAV_CHECK(used == key.size() && !key.empty() && id >= 0, where.str(),
               ": object id must be a non-negative integer, got '", key, "'");
  return id;
}

}  // namespace

ViewpointObjects loadBBoxFile(const std::filesystem::path& file) {
  ViewpointObjects result;
  const std::string stem = file.stem().string();
  const auto split = stem.rfind('_');
  WINNAV_CHECK(split != std::string::npos && split > 0 && split + 1 < stem.size(), file.string(),
               ": file name must be <scan>_<viewpoint>.json");
  result.scan = stem.substr(0, split);
  result.viewpoint = stem.substr(split + 1);
  const Json doc = readJsonFile(file);
  const JsonWhere where(file.string());
  asObject(doc, where);
  WINNAV_CHECK(doc.size() == 1 && doc.contains(result.viewpoint), where.str(),
               ": expected exactly one top-level key '", result.viewpoint,
               "' (the viewpoint of the file name)");
  const JsonWhere vpAt = where.key(result.viewpoint);
  const Json& objects = asObject(doc[result.viewpoint], vpAt);
  for (auto it = objects.begin(); it != objects.end(); ++it) {
    const JsonWhere at = vpAt.key(it.key());
    BBoxObject obj;
    obj.objId = parseObjId(it.key(), at);
    asObject(it.value(), at);
    obj.name = asString(requireField(it.value(), "name", at), at.field("name"));
    const JsonWhere posAt = at.field("visible_pos");
    const Json& pos = asArray(requireField(it.value(), "visible_pos", at), posAt);
    for (size_t k = 0; k < pos.size(); ++k) {
      const int64_t view = asInt(pos[k], posAt.element(k));
      WINNAV_CHECK(view >= 0 && view < 36, posAt.element(k).str(),
                   ": view index must be in 0..35, got ", view);
      obj.visibleViews.push_back(static_cast<int8_t>(view));
    }
    const JsonWhere boxAt = at.field("bbox2d");
    const Json& boxes =
        asArray(requireField(it.value(), "bbox2d", at), boxAt, static_cast<int64_t>(pos.size()));
    for (size_t k = 0; k < boxes.size(); ++k) {
      const Json& box = asArray(boxes[k], boxAt.element(k), 4);
      std::array<float, 4> b{};
      for (size_t c = 0; c < 4; ++c) {
        b[c] = static_cast<float>(asFiniteNumber(box[c], boxAt.element(k).element(c)));
      }
      WINNAV_CHECK(b[2] >= 0 && b[3] >= 0, boxAt.element(k).str(),
                   ": width and height must be non-negative");
      obj.boxesPx.push_back(b);
    }
    result.objects.push_back(std::move(obj));
  }
  return result;
}

std::vector<ViewpointObjects> loadBBoxDir(const std::filesystem::path& dir,
                                          const std::vector<std::string>& scans) {
  std::error_code ec;
  WINNAV_CHECK(std::filesystem::is_directory(dir, ec), dir.string(), ": not a directory");
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    if (!scans.empty()) {
      const std::string name = entry.path().filename().string();
      const bool wanted = std::any_of(scans.begin(), scans.end(), [&](const std::string& s) {
        return name.size() > s.size() && name.compare(0, s.size(), s) == 0 && name[s.size()] == '_';
      });
      if (!wanted) continue;
    }
    files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<ViewpointObjects> result(files.size());
  parallelFor(static_cast<int64_t>(files.size()), [&](int64_t i) {
    result[static_cast<size_t>(i)] = loadBBoxFile(files[static_cast<size_t>(i)]);
  });
  return result;
}

ObjectPositions loadObjectPositions(const std::filesystem::path& file) {
  const Json doc = readJsonFile(file);
  const JsonWhere where(file.string());
  asObject(doc, where);
  ObjectPositions result;
  for (auto scan = doc.begin(); scan != doc.end(); ++scan) {
    const JsonWhere scanAt = where.key(scan.key());
    auto& objects = result[scan.key()];
    for (auto obj = asObject(scan.value(), scanAt).begin(); obj != scan.value().end(); ++obj) {
      const JsonWhere at = scanAt.key(obj.key());
      const Json& xyz = asArray(obj.value(), at, 3);
      objects[parseObjId(obj.key(), at)] = {asFiniteNumber(xyz[0], at.element(0)),
                                            asFiniteNumber(xyz[1], at.element(1)),
                                            asFiniteNumber(xyz[2], at.element(2))};
    }
  }
  return result;
}

}  // namespace winnav::io
