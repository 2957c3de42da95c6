#pragma once
/// A contiguous, read-only range of T over storage owned elsewhere (C++17 stand-in for
/// std::span<const T>).
#include <cstddef>

namespace winnav {

template <typename T>
struct Range {
  const T* first = nullptr;
  const T* last = nullptr;
  const T* begin() const { return first; }
  const T* end() const { return last; }
  size_t size() const { return static_cast<size_t>(last - first); }
  bool empty() const { return first == last; }
  const T& operator[](size_t i) const { return first[i]; }
};

}  // namespace winnav
