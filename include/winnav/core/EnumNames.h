#pragma once
/// One name table per enum class, so that a choice (agent kind, map source, profile, ...) is
/// spelt once and parsed once at the edge (CLI flags, JSON files). An enum E opts in by
/// declaring, in its own namespace, `const NameTable<E, N>& names(E)` returning its table; ADL
/// then finds it for enumName, parseEnum and enumNames.
#include <array>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "winnav/core/Error.h"

namespace winnav {

template <typename E, size_t N>
using NameTable = std::array<std::pair<E, const char*>, N>;

/// The name of `value`; "?" when the table lacks it.
template <typename E>
const char* enumName(E value) {
  for (const auto& [e, name] : names(E{})) {
    if (e == value) return name;
  }
  return "?";
}

/// Every name in table order.
template <typename E>
std::vector<std::string> enumNames() {
  std::vector<std::string> out;
  for (const auto& entry : names(E{})) out.emplace_back(entry.second);
  return out;
}

/// "a, b or c": the names for an error message.
template <typename E>
std::string enumNameList() {
  const std::vector<std::string> all = enumNames<E>();
  std::string out;
  for (size_t i = 0; i < all.size(); ++i) {
    if (i > 0) out += i + 1 == all.size() ? " or " : ", ";
    out += all[i];
  }
  return out;
}

/// The value named `name`; throws Error "<context>: unknown <noun> '<name>' (expected a, b or
/// c)", e.g. "agent: unknown map source 'x' (expected predicted, gt, random or random-dir)".
template <typename E>
E parseEnum(const std::string& name, const std::string& context, const std::string& noun) {
  for (const auto& [e, n] : names(E{})) {
    if (name == n) return e;
  }
  throw Error(context + ": unknown " + noun + " '" + name + "' (expected " + enumNameList<E>() + ")");
}

}  // namespace winnav
