#include "GradientSync.h"

#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <algorithm>
#include <string>

#include "winnav/core/Error.h"

namespace winnav::train::detail {

GradientSync::GradientSync(const RankSpec& spec, std::chrono::milliseconds joinTimeout,
                           std::chrono::milliseconds opTimeout)
    : spec_(spec) {
  const std::string where = spec.masterAddr + ":" + std::to_string(spec.masterPort);
  try {
    c10d::TCPStoreOptions o;
    o.port = static_cast<uint16_t>(spec.masterPort);
    o.isServer = spec.rank == 0;
    o.numWorkers = static_cast<size_t>(spec.worldSize);
    o.waitWorkers = true;
    o.timeout = joinTimeout;
    store_ = c10::make_intrusive<c10d::TCPStore>(spec.masterAddr, o);
    auto options = c10d::ProcessGroupGloo::Options::create(opTimeout);
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(spec.masterAddr));
    options->threads = 1;
    group_ = c10::make_intrusive<c10d::ProcessGroupGloo>(store_, spec.rank, spec.worldSize, options);
  } catch (const std::exception& e) {
    fail("rank ", spec.rank, " of ", spec.worldSize, ": cannot join the process group at ", where, ": ", e.what());
  }
}

GradientSync::~GradientSync() = default;

void GradientSync::allreduce(torch::Tensor& buffer, const char* what) {
  std::vector<torch::Tensor> buffers{buffer};
  try {
    group_->allreduce(buffers)->wait();
  } catch (const std::exception& e) {
    fail("rank ", spec_.rank, " of ", spec_.worldSize, ": ", what, " all-reduce failed (did another rank stop?): ",
         e.what());
  }
}

std::vector<double> GradientSync::averageGradients(const std::vector<torch::Tensor>& parameters,
                                                   const std::vector<double>& scalars) {
  // Round 1 (float64, small): per parameter row (a 2-D or larger parameter's first dimension;
  // one row otherwise) whether this rank's gradient has a non-zero there, per parameter whether
  // it is defined, then the scalars. Summed, it says which rows any rank touched: an embedding's
  // gradient is zero in every row whose token no rank saw, and those rows are not sent.
  const size_t n = parameters.size(), k = scalars.size();
  std::vector<int64_t> rows(n), rowOffset(n);
  int64_t totalRows = 0;
  for (size_t i = 0; i < n; ++i) {
    rows[i] = parameters[i].dim() >= 2 ? parameters[i].size(0) : 1;
    rowOffset[i] = totalRows;
    totalRows += rows[i];
  }
  torch::Tensor flags = torch::zeros({totalRows + static_cast<int64_t>(n + k)}, torch::kFloat64);
  double* defined = flags.data_ptr<double>() + totalRows;
  for (size_t i = 0; i < n; ++i) {
    const torch::Tensor& g = parameters[i].grad();
    if (!g.defined()) continue;
    flags.narrow(0, rowOffset[i], rows[i]).copy_(g.reshape({rows[i], -1}).ne(0).any(1));
    defined[i] = 1.0;
  }
  std::copy(scalars.begin(), scalars.end(), defined + n);
  allreduce(flags, "gradient row");
  const double* f = flags.data_ptr<double>();
  // Round 2 (float32): the touched rows of every gradient, packed; summed, then divided.
  std::vector<torch::Tensor> touched(n);
  int64_t packed = 0;
  for (size_t i = 0; i < n; ++i) {
    if (f[totalRows + static_cast<int64_t>(i)] == 0) continue;  // undefined on every rank: stays so
    const torch::Tensor rowFlags = flags.narrow(0, rowOffset[i], rows[i]);
    touched[i] = rowFlags.gt(0).nonzero().reshape(-1);
    packed += touched[i].numel() * (parameters[i].numel() / rows[i]);
  }
  if (buffer_.numel() < packed) buffer_ = torch::empty({packed}, torch::kFloat32);
  torch::Tensor send = buffer_.narrow(0, 0, packed);
  int64_t at = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!touched[i].defined()) continue;
    const torch::Tensor& p = parameters[i];
    const int64_t width = p.numel() / rows[i], count = touched[i].numel() * width;
    torch::Tensor slot = send.narrow(0, at, count).view({touched[i].numel(), width});
    const torch::Tensor& g = p.grad();
    if (!g.defined()) {
      slot.zero_();
    } else if (touched[i].numel() == rows[i]) {
      slot.copy_(g.reshape({rows[i], width}));
    } else {
      slot.copy_(g.reshape({rows[i], width}).index_select(0, touched[i].to(g.device())));
    }
    at += count;
  }
  allreduce(send, "gradient");
  send.div_(spec_.worldSize);
  at = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!touched[i].defined()) continue;
    const torch::Tensor& p = parameters[i];
    const int64_t width = p.numel() / rows[i], count = touched[i].numel() * width;
    const torch::Tensor mean = send.narrow(0, at, count).view({touched[i].numel(), width}).to(p.options());
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    torch::Tensor g2 = p.mutable_grad().view({rows[i], width});
    if (touched[i].numel() == rows[i]) {
      g2.copy_(mean);
    } else {
      g2.index_copy_(0, touched[i].to(p.device()), mean);
    }
    at += count;
  }
  return std::vector<double>(f + totalRows + static_cast<int64_t>(n), f + totalRows + static_cast<int64_t>(n + k));
}

void GradientSync::barrier() {
  try {
    group_->barrier()->wait();
  } catch (const std::exception& e) {
    fail("rank ", spec_.rank, " of ", spec_.worldSize, ": barrier failed (did another rank stop?): ", e.what());
  }
}

}  // namespace winnav::train::detail
