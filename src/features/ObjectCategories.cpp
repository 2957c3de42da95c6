#include "winnav/features/ObjectCategories.h"

#include "winnav/core/Error.h"
#include "winnav/core/RoomTypes.h"
#include "winnav/world/House.h"

namespace winnav::features {
namespace fs = std::filesystem;

ObjectCategories::ObjectCategories(const fs::path& root)
    : root_(root), mappingFile_(root / "metadata" / "category_mapping.tsv") {
  if (fs::exists(mappingFile_)) mapping_ = io::CategoryMapping::load(mappingFile_);
}

bool ObjectCategories::procedural(const std::string& scan) const {
  return fs::exists(root_ / "houses" / (scan + ".json"));
}

ScanObjectCategories ObjectCategories::scan(const std::string& scan) const {
  ScanObjectCategories s;
  s.scan_ = scan;
  s.houseFile_ = root_ / "houses" / (scan + ".json");
  s.mappingFile_ = mappingFile_;
  s.procedural_ = fs::exists(s.houseFile_);
  s.mapping_ = mapping_ ? &*mapping_ : nullptr;
  if (s.procedural_) {
    for (const world::Object& o : world::readHouse(s.houseFile_).objects) {
      const int32_t cat = mpcat40Index(o.category);
      WINNAV_CHECK(cat >= 0, s.houseFile_.string(), ": object ", o.objId, ": field 'category': '", o.category,
                   "' is not an mpcat40 category");
      s.byObject_[o.objId] = cat;
    }
  }
  return s;
}

int32_t ScanObjectCategories::of(int64_t objId, const std::string& rawName, const std::string& file) const {
  if (procedural_) {
    const auto it = byObject_.find(objId);
    WINNAV_CHECK(it != byObject_.end(), file, ": object ", objId, " is not in ", houseFile_.string());
    return it->second;
  }
  WINNAV_CHECK(mapping_ != nullptr, file, ": object ", objId, ": cannot map its category without ",
               mappingFile_.string());
  const int32_t cat = mapping_->find(rawName);
  WINNAV_CHECK(cat >= 0, file, ": object ", objId, ": field 'name': '", rawName, "' is not in ",
               mappingFile_.string());
  return cat;
}

}  // namespace winnav::features
