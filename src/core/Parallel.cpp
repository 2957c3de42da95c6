#include "winnav/core/Parallel.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace winnav {

int32_t defaultThreadCount() {
  if (const char* env = std::getenv("WINNAV_THREADS")) {
    const int value = std::atoi(env);
    if (value > 0) return value;
  }
  return std::max(1, static_cast<int32_t>(std::thread::hardware_concurrency()));
}

void parallelFor(int64_t count, const std::function<void(int64_t)>& fn, int32_t threads) {
  if (count <= 0) return;
  if (threads <= 0) threads = defaultThreadCount();
  const int64_t numWorkers = std::min<int64_t>(threads, count);
  if (numWorkers == 1) {
    for (int64_t i = 0; i < count; ++i) fn(i);
    return;
  }
  std::atomic<int64_t> next{0};
  std::exception_ptr firstError;
  std::mutex errorMutex;
  auto worker = [&] {
    for (int64_t i = next++; i < count; i = next++) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(errorMutex);
        if (!firstError) firstError = std::current_exception();
        next = count;  // stop handing out work
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<size_t>(numWorkers - 1));
  for (int64_t t = 1; t < numWorkers; ++t) pool.emplace_back(worker);
  worker();
  for (auto& thread : pool) thread.join();
  if (firstError) std::rethrow_exception(firstError);
}

}  // namespace winnav
