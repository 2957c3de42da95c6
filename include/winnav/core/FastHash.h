#pragma once
/// A string hash for identifier tables. Matterport3D viewpoint ids are 32 random hex digits,
/// so hashing their first and last 8 bytes is as good as hashing all of them and several times
/// faster than std::hash's full byte loop (id lookups dominate submission validation).
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>

namespace winnav {

struct FastStringHash {
  size_t operator()(const std::string& s) const noexcept {
    if (s.size() < 16) return std::hash<std::string>{}(s);
    uint64_t a = 0, b = 0;
    std::memcpy(&a, s.data(), 8);
    std::memcpy(&b, s.data() + s.size() - 8, 8);
    uint64_t x = a ^ (b * 0x9E3779B97F4A7C15ull) ^ s.size();
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return static_cast<size_t>(x ^ (x >> 31));
  }
};

}  // namespace winnav
