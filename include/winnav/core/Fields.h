#pragma once
/// Configs declared once. A config struct lists each field once, in a static member template
///
///   template <typename Self, typename Visit> static void fields(Self& self, Visit&& visit) {
///     visit(Field("iterations", "training iterations").flag("--iterations").atLeast(1), self.iterations);
///     ...
///   }
///
/// (Self is the config or a const config), and that one list drives the range checks and their
/// messages (validateFields below), JSON read and write (io/ConfigJson.h) and the CLI flags
/// with their defaults in --help (apps/winnav). Fields are integers, doubles, bools, strings,
/// paths or enum classes with a name table (core/EnumNames.h).
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

#include "winnav/core/Error.h"

namespace winnav {

/// What a config field is: its name (the JSON key and the name in messages), help text, CLI
/// flag and, for numbers, the valid range.
struct Field {
  const char* name = "";
  const char* help = "";
  const char* cliFlag = "";  ///< "--batch"; empty: no flag of its own
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool minExclusive = false, maxExclusive = false;
  /// A field added after files were written with the config: reading a file without it keeps
  /// the default (io/ConfigJson.h), so older run folders still load and resume.
  bool optionalInFiles = false;

  constexpr Field(const char* fieldName, const char* helpText) : name(fieldName), help(helpText) {}
  constexpr Field flag(const char* f) const { Field c = *this; c.cliFlag = f; return c; }
  constexpr Field addedLater() const { Field c = *this; c.optionalInFiles = true; return c; }
  /// value >= lo
  constexpr Field atLeast(double lo) const { Field c = *this; c.min = lo; return c; }
  /// value > lo
  constexpr Field above(double lo) const { Field c = *this; c.min = lo; c.minExclusive = true; return c; }
  /// value < hi
  constexpr Field below(double hi) const { Field c = *this; c.max = hi; c.maxExclusive = true; return c; }
  /// value <= hi
  constexpr Field atMost(double hi) const { Field c = *this; c.max = hi; return c; }
  /// lo <= value <= hi
  constexpr Field in(double lo, double hi) const { Field c = *this; c.min = lo; c.max = hi; return c; }
  /// lo <= value < hi
  constexpr Field inOpen(double lo, double hi) const {
    Field c = in(lo, hi);
    c.maxExclusive = true;
    return c;
  }

  bool bounded() const { return std::isfinite(min) || std::isfinite(max); }
  /// ">= 1", "> 0", "in 1..100", "in [0, 1)": the range as the messages say it.
  std::string rangeText(bool integral) const {
    std::ostringstream s;
    if (std::isfinite(min) && std::isfinite(max)) {
      if (integral && !minExclusive && !maxExclusive) {
        s << "in " << min << ".." << max;
      } else {
        s << "in " << (minExclusive ? "(" : "[") << min << ", " << max << (maxExclusive ? ")" : "]");
      }
    } else if (std::isfinite(min)) {
      s << (minExclusive ? "> " : ">= ") << min;
    } else if (std::isfinite(max)) {
      s << (maxExclusive ? "< " : "<= ") << max;
    }
    return s.str();
  }
  /// Whether `v` lies in the range (NaN never does).
  bool contains(double v) const {
    if (std::isnan(v)) return false;
    if (minExclusive ? !(v > min) : !(v >= min)) return false;
    if (maxExclusive ? !(v < max) : !(v <= max)) return false;
    return true;
  }
};

/// Throws Error "<context>: <name> must be <range>, got <value>" for the first number out of
/// its range (a double must also be finite).
template <typename Config>
void validateFields(const Config& config, const std::string& context) {
  Config::fields(config, [&](const Field& f, const auto& value) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      const double v = static_cast<double>(value);
      if constexpr (std::is_floating_point_v<T>) {
        WINNAV_CHECK(std::isfinite(v), context, ": ", f.name, " must be a finite number, got ", value);
      }
      WINNAV_CHECK(!f.bounded() || f.contains(v), context, ": ", f.name, " must be ",
                   f.rangeText(std::is_integral_v<T>), ", got ", value);
    }
  });
}

}  // namespace winnav
