#pragma once
// Internal to winnav_train: the gradients of data-parallel ranks averaged over a c10d
// ProcessGroupGloo, one flat all-reduce per iteration. The same buffer carries a few scalars
// that every rank needs (the losses for the log, rank 0's decision to stop), summed.
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/Store.hpp>
#include <torch/torch.h>

#include <chrono>
#include <memory>
#include <vector>

#include "winnav/train/Distributed.h"

namespace winnav::train::detail {

class GradientSync {
 public:
  /// Joins the group of `spec` (rank 0 hosts the store); blocks until every rank has joined
  /// or `joinTimeout` passes, then throws Error naming MASTER_ADDR:MASTER_PORT. A collective
  /// that waits longer than `opTimeout` for another rank throws.
  GradientSync(const RankSpec& spec, std::chrono::milliseconds joinTimeout, std::chrono::milliseconds opTimeout);
  ~GradientSync();
  int32_t rank() const { return spec_.rank; }
  int32_t worldSize() const { return spec_.worldSize; }

  /// Replaces every parameter's gradient by the mean over ranks, treating a rank's undefined
  /// gradient as zeros; a gradient undefined on every rank stays undefined (so AdamW skips it
  /// as it would in one process on the union of the batches). Only rows that some rank's
  /// gradient touches travel (an embedding's other rows are zero everywhere). Returns the sums
  /// over ranks of `scalars`.
  std::vector<double> averageGradients(const std::vector<torch::Tensor>& parameters,
                                       const std::vector<double>& scalars);
  /// Waits for every rank.
  void barrier();

 private:
  void allreduce(torch::Tensor& buffer, const char* what);

  RankSpec spec_;
  torch::Tensor buffer_;  ///< the packed gradients, kept across iterations
  c10::intrusive_ptr<c10d::Store> store_;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group_;
};

}  // namespace winnav::train::detail
