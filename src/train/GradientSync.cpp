#include "GradientSync.h"

#include <torch/csrc/distributed/c10d/TCPStore.hpp>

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

std::vector<double> GradientSync::averageGradients(const std::vector<torch::Tensor>& parameters,
                                                   const std::vector<double>& scalars) {
  // One flat float64 buffer: every gradient (zeros where undefined), then one "defined" count
  // per parameter, then the scalars. float64 keeps the sum of float32 gradients exact enough
  // that the mean does not depend on the rank order.
  int64_t numel = 0;
  for (const torch::Tensor& p : parameters) numel += p.numel();
  const int64_t n = static_cast<int64_t>(parameters.size()), k = static_cast<int64_t>(scalars.size());
  torch::Tensor flat = torch::zeros({numel + n + k}, torch::kFloat64);
  int64_t at = 0;
  for (int64_t i = 0; i < n; ++i) {
    const torch::Tensor& p = parameters[static_cast<size_t>(i)];
    const torch::Tensor& g = p.grad();
    if (g.defined()) {
      flat.narrow(0, at, p.numel()).copy_(g.reshape(-1));
      flat[numel + i] = 1.0;
    }
    at += p.numel();
  }
  for (int64_t j = 0; j < k; ++j) flat[numel + n + j] = scalars[static_cast<size_t>(j)];
  std::vector<torch::Tensor> buffers{flat};
  try {
    group_->allreduce(buffers)->wait();
  } catch (const std::exception& e) {
    fail("rank ", spec_.rank, " of ", spec_.worldSize, ": gradient all-reduce failed (did another rank stop?): ",
         e.what());
  }
  const double* counts = flat.data_ptr<double>() + numel;
  at = 0;
  for (int64_t i = 0; i < n; ++i) {
    const torch::Tensor& p = parameters[static_cast<size_t>(i)];
    if (counts[i] > 0) {
      torch::Tensor mean = flat.narrow(0, at, p.numel()).div(spec_.worldSize).view(p.sizes()).to(p.options());
      if (p.grad().defined()) {
        p.mutable_grad().copy_(mean);
      } else {
        p.mutable_grad() = mean;
      }
    }
    at += p.numel();
  }
  return std::vector<double>(counts + n, counts + n + k);
}

void GradientSync::barrier() {
  try {
    group_->barrier()->wait();
  } catch (const std::exception& e) {
    fail("rank ", spec_.rank, " of ", spec_.worldSize, ": barrier failed (did another rank stop?): ", e.what());
  }
}

}  // namespace winnav::train::detail
