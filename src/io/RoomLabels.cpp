#include "winnav/io/RoomLabels.h"

#include <cmath>
#include <map>

#include "winnav/core/Error.h"
#include "winnav/io/JsonReader.h"

namespace winnav::io {

const RoomLabel* RoomLabels::find(const std::string& scan, const std::string& viewpoint) const {
  const auto s = scans.find(scan);
  if (s == scans.end()) return nullptr;
  const auto v = s->second.find(viewpoint);
  return v == s->second.end() ? nullptr : &v->second;
}

RoomLabels loadRoomLabels(const std::filesystem::path& file) {
  const Json doc = readJsonFile(file);
  const JsonWhere where(file.string());
  RoomLabels result;
  const JsonWhere infoAt = where.field("label_info");
  const Json& info = requireField(doc, "label_info", where);
  const JsonWhere l2iAt = infoAt.field("label2index");
  const Json& label2index = asObject(requireField(info, "label2index", infoAt), l2iAt);
  std::map<std::string, int32_t> indexOf;
  for (auto it = label2index.begin(); it != label2index.end(); ++it) {
    const int64_t index = asInt(it.value(), l2iAt.key(it.key()));
    WINNAV_CHECK(index >= 0 && index < 1000, l2iAt.key(it.key()).str(), ": bad index ", index);
    indexOf[it.key()] = static_cast<int32_t>(index);
  }
  WINNAV_CHECK(!indexOf.empty(), l2iAt.str(), ": no labels");
  result.codes.assign(indexOf.size(), "");
  result.names.assign(indexOf.size(), "");
  const Json* names = info.contains("label_name") ? &info["label_name"] : nullptr;
  for (const auto& [code, index] : indexOf) {
    WINNAV_CHECK(static_cast<size_t>(index) < result.codes.size() && result.codes[index].empty(),
                 l2iAt.str(), ": indices must be 0..", indexOf.size() - 1,
                 " without repeats (code '", code, "' has ", index, ")");
    result.codes[index] = code;
    result.names[index] = code;
    if (names != nullptr && names->is_object() && names->contains(code) &&
        (*names)[code].is_string()) {
      result.names[index] = (*names)[code].get<std::string>();
    }
  }
  const JsonWhere panoAt = where.field("pano_info");
  const Json& pano = asObject(requireField(doc, "pano_info", where), panoAt);
  for (auto scan = pano.begin(); scan != pano.end(); ++scan) {
    const JsonWhere scanAt = panoAt.key(scan.key());
    auto& labels = result.scans[scan.key()];
    for (auto vp = asObject(scan.value(), scanAt).begin(); vp != scan.value().end(); ++vp) {
      const JsonWhere at = scanAt.key(vp.key());
      asObject(vp.value(), at);
      RoomLabel label;
      label.code = asString(requireField(vp.value(), "label", at), at.field("label"));
      const auto known = indexOf.find(label.code);
      WINNAV_CHECK(known != indexOf.end(), at.field("label").str(), ": unknown room code '",
                   label.code, "'");
      label.labelIndex = known->second;
      if (vp.value().contains("label_index")) {
        const int64_t stored = asInt(vp.value()["label_index"], at.field("label_index"));
        WINNAV_CHECK(stored == label.labelIndex, at.field("label_index").str(), ": is ", stored,
                     " but label '", label.code, "' has index ", label.labelIndex);
      }
      const double region = asNumberOrNumericString(requireField(vp.value(), "region_index", at),
                                                    at.field("region_index"));
      // The real file marks viewpoints outside any region instance with -1 (label 'z').
      WINNAV_CHECK(region >= -1 && std::floor(region) == region && region < 1e6,
                   at.field("region_index").str(), ": expected an integer >= -1, got ", region);
      label.regionIndex = static_cast<int32_t>(region);
      const JsonWhere posAt = at.field("position");
      const Json& pos = asArray(requireField(vp.value(), "position", at), posAt, 3);
      for (size_t k = 0; k < 3; ++k)
        label.position[k] = asNumberOrNumericString(pos[k], posAt.element(k));
      labels.emplace(vp.key(), std::move(label));
    }
  }
  return result;
}

}  // namespace winnav::io
