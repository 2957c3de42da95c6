#pragma once
/// Minimal data parallelism over an index range with std::thread. Work items are claimed through
/// an atomic counter, so results must be written to per-index slots to stay independent of the
/// thread count. The first exception thrown by any item is rethrown on the calling thread after
/// all workers stopped.
#include <cstdint>
#include <functional>

namespace winnav {

/// Number of worker threads to use by default: WINNAV_THREADS if set, else the hardware count.
int32_t defaultThreadCount();

/// Calls fn(i) for every i in [0, count) on up to `threads` threads (<= 0: default count).
void parallelFor(int64_t count, const std::function<void(int64_t)>& fn, int32_t threads = 0);

}  // namespace winnav
