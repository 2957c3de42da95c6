#include "winnav/core/PhaseClock.h"

#include <atomic>
#include <chrono>
#include <cstring>
#include <mutex>

namespace winnav::phases {
namespace {

std::atomic<bool> gOn{false};
thread_local PhaseScope* gInnermost = nullptr;
std::mutex gMutex;
std::vector<std::pair<const char*, double>>& table() {
  static std::vector<std::pair<const char*, double>> t;
  return t;
}

long long nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

void enable(bool on) { gOn.store(on, std::memory_order_relaxed); }
bool enabled() { return gOn.load(std::memory_order_relaxed); }

void add(const char* phase, double seconds) {
  const std::lock_guard<std::mutex> lock(gMutex);
  for (auto& [name, total] : table()) {
    if (name == phase || std::strcmp(name, phase) == 0) {
      total += seconds;
      return;
    }
  }
  table().emplace_back(phase, seconds);
}

std::vector<std::pair<std::string, double>> take() {
  const std::lock_guard<std::mutex> lock(gMutex);
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [name, total] : table()) out.emplace_back(name, total);
  table().clear();
  return out;
}

PhaseScope::PhaseScope(const char* phase) : phase_(enabled() ? phase : nullptr) {
  if (phase_ == nullptr) return;
  const long long now = nowNs();
  outer_ = gInnermost;
  if (outer_ != nullptr) outer_->ownNs_ += now - outer_->startNs_;
  gInnermost = this;
  startNs_ = now;
}

PhaseScope::~PhaseScope() {
  if (phase_ == nullptr) return;
  const long long now = nowNs();
  add(phase_, 1e-9 * static_cast<double>(ownNs_ + now - startNs_));
  gInnermost = outer_;
  if (outer_ != nullptr) outer_->startNs_ = now;
}

}  // namespace winnav::phases
