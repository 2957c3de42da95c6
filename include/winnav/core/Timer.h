#pragma once
/// Wall-clock timing for progress lines, logs and benchmarks (a monotonic clock).
#include <chrono>

namespace winnav {

/// Starts on construction; seconds() is the time since then (or since the last restart()).
class Timer {
 public:
  using Clock = std::chrono::steady_clock;
  Timer() : start_(Clock::now()) {}
  void restart() { start_ = Clock::now(); }
  double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  double milliseconds() const { return 1000.0 * seconds(); }

 private:
  Clock::time_point start_;
};

}  // namespace winnav
