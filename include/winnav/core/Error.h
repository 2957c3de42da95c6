#pragma once
/// Error handling in two tiers (see docs/architecture.md):
///  - WINNAV_CHECK(cond, parts...): anything a user or a file can get wrong. Always on; throws
///    winnav::Error whose message is the streamed parts, e.g.
///    `WINNAV_CHECK(ok, file, ": entry ", i, ": field 'path': ...")`.
///  - WINNAV_ASSERT(cond): our own invariants; compiled only in debug/sanitizer builds.
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace winnav {

/// The one exception type of the library. what() is a single line meant for a person: it names
/// the file, the entry and the field that were wrong, and the bad value.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

namespace detail {
template <typename... Parts>
std::string concat(Parts&&... parts) {
  std::ostringstream out;
  (out << ... << std::forward<Parts>(parts));
  return out.str();
}
[[noreturn]] void assertionFailed(const char* expr, const char* file, int line);
}  // namespace detail

/// Throws winnav::Error with the streamed parts as message.
template <typename... Parts>
[[noreturn]] void fail(Parts&&... parts) {
  throw Error(detail::concat(std::forward<Parts>(parts)...));
}

}  // namespace winnav

#define WINNAV_CHECK(cond, ...)               \
  do {                                        \
    if (!(cond)) ::winnav::fail(__VA_ARGS__); \
  } while (false)

#if !defined(NDEBUG) || defined(WINNAV_ENABLE_ASSERTS)
#define WINNAV_ASSERT(cond)                                                    \
  do {                                                                         \
    if (!(cond)) ::winnav::detail::assertionFailed(#cond, __FILE__, __LINE__); \
  } while (false)
#else
#define WINNAV_ASSERT(cond) \
  do {                      \
  } while (false)
#endif
