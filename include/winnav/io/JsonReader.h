#pragma once
/// Strict JSON access for loaders: every accessor takes a JsonWhere that says where in which
/// file the value sits, and throws winnav::Error naming that place and the bad value, e.g.
/// `R2R_val_unseen.json: entry 17: field 'heading': expected a finite number, got "abc"`.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace winnav::io {

using Json = nlohmann::json;

/// A printable location inside a JSON document: file, then entry indices and keys.
class JsonWhere {
 public:
  explicit JsonWhere(std::string file) : text_(std::move(file)) {}
  JsonWhere entry(size_t index) const {
    return JsonWhere(text_ + ": entry " + std::to_string(index));
  }
  JsonWhere key(const std::string& name) const { return JsonWhere(text_ + ": key '" + name + "'"); }
  JsonWhere field(const std::string& name) const {
    return JsonWhere(text_ + ": field '" + name + "'");
  }
  JsonWhere element(size_t index) const {
    return JsonWhere(text_ + "[" + std::to_string(index) + "]");
  }
  const std::string& str() const { return text_; }

 private:
  std::string text_;
};

/// The deepest nesting of arrays and objects a winnav JSON input may have (real files nest at
/// most 5 deep). Deeper documents are refused before they are parsed: printing or destroying a
/// value nested 100,000 deep recurses once per level and overflows the stack.
constexpr int32_t kMaxJsonDepth = 256;

/// Parses `text`, whose origin `label` (a file name, "file: line 7") starts every error: not
/// valid JSON (with the byte offset), nested deeper than kMaxJsonDepth (with the offset where
/// the limit is crossed), a number out of range, or out of memory. Throws Error.
Json parseJson(const std::string& text, const std::string& label);

/// Reads and parses a whole file (parseJson). Throws Error naming the file when it cannot be
/// opened, is larger than 1 GiB or is not valid JSON (including truncation).
Json readJsonFile(const std::filesystem::path& file);

/// A short, printable rendering of a value for error messages (type and up to ~40 characters).
std::string describe(const Json& value);

/// obj[key]; obj must be an object and the key present, else Error at `where`.
const Json& requireField(const Json& obj, const std::string& key, const JsonWhere& where);
const Json& asObject(const Json& value, const JsonWhere& where);
/// An array; when expectedSize >= 0 its length must match.
const Json& asArray(const Json& value, const JsonWhere& where, int64_t expectedSize = -1);
std::string asString(const Json& value, const JsonWhere& where);
/// A finite number (NaN and infinities are rejected; JSON itself cannot hold them, but
/// nlohmann accepts them from some writers).
double asFiniteNumber(const Json& value, const JsonWhere& where);
/// An integral number (a float with a fractional part is rejected).
int64_t asInt(const Json& value, const JsonWhere& where);
bool asBool(const Json& value, const JsonWhere& where);
/// A finite number written either as a JSON number or as a string ("1.25"), as in
/// vp2room_label.json.
double asNumberOrNumericString(const Json& value, const JsonWhere& where);

}  // namespace winnav::io
