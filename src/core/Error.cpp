#include "winnav/core/Error.h"

#include <cstdio>
#include <cstdlib>

namespace winnav::detail {

void assertionFailed(const char* expr, const char* file, int line) {
  // An invariant of our own broke: this is a bug, not bad input, so stop loudly.
  std::fprintf(stderr, "winnav internal error: assertion '%s' failed at %s:%d\n", expr, file, line);
  std::abort();
}

}  // namespace winnav::detail
