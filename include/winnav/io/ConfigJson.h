#pragma once
/// JSON of a config declared once with core/Fields.h: every field under its name, paths
/// written absolute ("" when empty), enum classes by name (core/EnumNames.h).
/// configFromJson requires every field (except those marked Field::addedLater, which keep
/// their default when absent), checks its JSON type, that an integer fits the
/// field's type and that an enum name is known, and names the file and field on error; the
/// caller then validates the values.
#include <filesystem>
#include <limits>
#include <string>
#include <type_traits>

#include "winnav/core/EnumNames.h"
#include "winnav/core/Error.h"
#include "winnav/core/Fields.h"
#include "winnav/io/JsonReader.h"

namespace winnav::io {

template <typename Config>
Json configToJson(const Config& config) {
  Json j = Json::object();
  Config::fields(config, [&](const Field& f, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, std::filesystem::path>) {
      j[f.name] = value.empty() ? "" : std::filesystem::absolute(value).string();
    } else if constexpr (std::is_enum_v<T>) {
      j[f.name] = enumName(value);
    } else {
      j[f.name] = value;
    }
  });
  return j;
}

template <typename Config>
Config configFromJson(const Json& j, const JsonWhere& where) {
  asObject(j, where);
  Config config;
  Config::fields(config, [&](const Field& f, auto& value) {
    using T = std::decay_t<decltype(value)>;
    if (f.optionalInFiles && (!j.is_object() || !j.contains(f.name))) return;
    const Json& v = requireField(j, f.name, where);
    const JsonWhere at = where.field(f.name);
    if constexpr (std::is_same_v<T, bool>) {
      value = asBool(v, at);
    } else if constexpr (std::is_integral_v<T>) {
      const int64_t n = asInt(v, at);
      if constexpr (std::is_signed_v<T>) {
        WINNAV_CHECK(n >= std::numeric_limits<T>::min() && n <= std::numeric_limits<T>::max(), at.str(), ": ", n,
                     " does not fit a ", sizeof(T) * 8, "-bit integer");
      } else {
        WINNAV_CHECK(n >= 0, at.str(), ": expected a non-negative integer, got ", n);
      }
      value = static_cast<T>(n);
    } else if constexpr (std::is_floating_point_v<T>) {
      value = asFiniteNumber(v, at);
    } else if constexpr (std::is_enum_v<T>) {
      value = parseEnum<T>(asString(v, at), at.str(), "name");
    } else {
      value = asString(v, at);  // std::string or std::filesystem::path
    }
  });
  return config;
}

/// A config's toJson() output read back from `file` and validated; every error is prefixed
/// with the file's name.
template <typename Config>
Config readValidatedConfig(const Json& j, const std::string& file) {
  const Config c = configFromJson<Config>(j, JsonWhere(file + ": train"));
  try {
    c.validate();
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
  return c;
}

}  // namespace winnav::io
