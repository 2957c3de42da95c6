#pragma once
/// Where the time of a training iteration goes: wall time accumulated per named phase while
/// the clock is on (`winnav bench train`). Off, a PhaseScope costs one relaxed atomic load. One
/// process-wide table. Scopes nest per thread and time exclusively: while an inner scope runs,
/// the outer one's clock is paused, so every second is counted once.
#include <string>
#include <utility>
#include <vector>

namespace winnav::phases {

void enable(bool on);
bool enabled();
/// Adds `seconds` to `phase` (a string literal: the table keeps the pointer's text).
void add(const char* phase, double seconds);
/// Every phase with its total seconds, in order of first use; then clears the table.
std::vector<std::pair<std::string, double>> take();

/// Times its own lifetime, less that of the scopes inside it, into `phase` when the clock is on.
class PhaseScope {
 public:
  explicit PhaseScope(const char* phase);
  ~PhaseScope();
  PhaseScope(const PhaseScope&) = delete;
  PhaseScope& operator=(const PhaseScope&) = delete;

 private:
  const char* phase_;
  PhaseScope* outer_ = nullptr;
  long long startNs_ = 0, ownNs_ = 0;
};

}  // namespace winnav::phases
