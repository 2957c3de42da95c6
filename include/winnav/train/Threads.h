#pragma once
/// The one place that sets how many threads LibTorch uses (trainers, runners, benchmarks).
/// Debian's LibTorch calls the pthreads OpenBLAS, whose own worker threads spin in
/// sched_yield on the small matrices of these models (measured: a third of the time in the
/// kernel on 2 cores), so BLAS runs single-threaded inside LibTorch's intra-op threads.
#include <torch/torch.h>

extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace winnav::train {

inline void setTorchThreads(int threads) {
  torch::set_num_threads(threads);
  if (openblas_set_num_threads != nullptr) openblas_set_num_threads(1);
}

}  // namespace winnav::train
