#pragma once
/// The progress bar of long work's progress lines: "[#######-------------]" for a fraction
/// in [0, 1] (clamped), 20 characters between the brackets.
#include <algorithm>
#include <string>

namespace winnav {

inline std::string progressBar(double fraction) {
  constexpr int kWidth = 20;
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * kWidth);
  return "[" + std::string(static_cast<size_t>(filled), '#') + std::string(static_cast<size_t>(kWidth - filled), '-') +
         "]";
}

}  // namespace winnav
