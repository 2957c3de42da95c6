#pragma once
/// The progress bar of long work's progress lines: "[#######-------------]" for a fraction
/// in [0, 1] (clamped), 20 characters between the brackets; and the time left, estimated.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace winnav {

inline std::string progressBar(double fraction) {
  constexpr int kWidth = 20;
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * kWidth);
  return "[" + std::string(static_cast<size_t>(filled), '#') + std::string(static_cast<size_t>(kWidth - filled), '-') +
         "]";
}

/// "ETA 1h04m", "ETA 3m07s", "ETA 12s": the time `remaining` more units of work take at the
/// average rate of the `done` units that took `elapsedSeconds` (validations and the like
/// included). "ETA ?" before the first unit is done; "done" when nothing remains.
inline std::string etaText(double elapsedSeconds, int64_t done, int64_t remaining) {
  if (remaining <= 0) return "done";
  if (done <= 0 || !(elapsedSeconds >= 0)) return "ETA ?";
  const double left = elapsedSeconds / static_cast<double>(done) * static_cast<double>(remaining);
  const int64_t s = std::llround(std::min(left, 1e9));
  char buf[48];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "ETA %lldh%02lldm", static_cast<long long>(s / 3600),
                  static_cast<long long>(s % 3600 / 60));
  } else if (s >= 60) {
    std::snprintf(buf, sizeof buf, "ETA %lldm%02llds", static_cast<long long>(s / 60), static_cast<long long>(s % 60));
  } else {
    std::snprintf(buf, sizeof buf, "ETA %llds", static_cast<long long>(s));
  }
  return buf;
}

}  // namespace winnav
