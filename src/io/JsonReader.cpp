#include "winnav/io/JsonReader.h"

#include <cmath>

#include "winnav/core/BoundedRead.h"
#include "winnav/core/Error.h"

namespace winnav::io {

Json parseJson(const std::string& text, const std::string& label) {
  // Nesting outside strings, in one pass; nothing deep reaches the parser.
  int32_t depth = 0;
  bool inString = false, escaped = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (inString) {
      if (escaped) {
        escaped = false;
      } else if (ch == '\\') {
        escaped = true;
      } else if (ch == '"') {
        inString = false;
      }
    } else if (ch == '"') {
      inString = true;
    } else if (ch == '[' || ch == '{') {
      WINNAV_CHECK(++depth <= kMaxJsonDepth, label, ": JSON nested more than ", kMaxJsonDepth,
                   " levels deep at byte ", i, " of ", text.size());
    } else if (ch == ']' || ch == '}') {
      --depth;
    }
  }
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // e.byte is the offset of the failure: report it so a truncated file is easy to recognise.
    fail(label, ": not valid JSON at byte ", e.byte, " of ", text.size(), ": ", e.what());
  } catch (const Json::exception& e) {
    // e.g. out_of_range for a number beyond double range (1e400).
    fail(label, ": unreadable JSON value: ", e.what());
  } catch (const std::bad_alloc&) {
    fail(label, ": not enough memory to parse this JSON (", text.size(), " bytes)");
  }
}

Json readJsonFile(const std::filesystem::path& file) {
  const std::string text = readTextBounded(file);
  WINNAV_CHECK(!text.empty(), file.string(), ": file is empty");
  return parseJson(text, file.string());
}

std::string describe(const Json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return std::string(value.type_name()) + " " + text;
}

const Json& asObject(const Json& value, const JsonWhere& where) {
  WINNAV_CHECK(value.is_object(), where.str(), ": expected an object, got ", describe(value));
  return value;
}

const Json& requireField(const Json& obj, const std::string& key, const JsonWhere& where) {
  asObject(obj, where);
  const auto it = obj.find(key);
  WINNAV_CHECK(it != obj.end(), where.str(), ": missing field '", key, "'");
  return *it;
}

const Json& asArray(const Json& value, const JsonWhere& where, int64_t expectedSize) {
  WINNAV_CHECK(value.is_array(), where.str(), ": expected an array, got ", describe(value));
  WINNAV_CHECK(expectedSize < 0 || static_cast<int64_t>(value.size()) == expectedSize, where.str(),
               ": expected ", expectedSize, " elements, got ", value.size());
  return value;
}

std::string asString(const Json& value, const JsonWhere& where) {
  WINNAV_CHECK(value.is_string(), where.str(), ": expected a string, got ", describe(value));
  return value.get<std::string>();
}

double asFiniteNumber(const Json& value, const JsonWhere& where) {
  WINNAV_CHECK(value.is_number(), where.str(), ": expected a number, got ", describe(value));
  const double x = value.get<double>();
  WINNAV_CHECK(std::isfinite(x), where.str(), ": expected a finite number, got ", x);
  return x;
}

int64_t asInt(const Json& value, const JsonWhere& where) {
  if (value.is_number_unsigned()) {
    const uint64_t u = value.get<uint64_t>();
    WINNAV_CHECK(u <= static_cast<uint64_t>(INT64_MAX), where.str(), ": integer out of range: ",
                 describe(value));
    return static_cast<int64_t>(u);
  }
  if (value.is_number_integer()) return value.get<int64_t>();
  if (value.is_number_float()) {
    const double x = value.get<double>();
    constexpr double kLimit = 9.2e18;  // inside ±2^63, so the cast below is defined
    WINNAV_CHECK(std::isfinite(x) && std::floor(x) == x && std::abs(x) < kLimit, where.str(),
                 ": expected an integer, got ", describe(value));
    return static_cast<int64_t>(x);
  }
  fail(where.str(), ": expected an integer, got ", describe(value));
}

bool asBool(const Json& value, const JsonWhere& where) {
  WINNAV_CHECK(value.is_boolean(), where.str(), ": expected true or false, got ", describe(value));
  return value.get<bool>();
}

double asNumberOrNumericString(const Json& value, const JsonWhere& where) {
  if (value.is_number()) return asFiniteNumber(value, where);
  WINNAV_CHECK(value.is_string(), where.str(), ": expected a number, got ", describe(value));
  const std::string text = value.get<std::string>();
  size_t used = 0;
  double x = 0;
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  WINNAV_CHECK(used == text.size() && !text.empty() && std::isfinite(x), where.str(),
               ": expected a number, got ", describe(value));
  return x;
}

}  // namespace winnav::io
