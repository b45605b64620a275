#pragma once
// splitmix64: a seeded random stream with the same values on every platform, for the golden recorders
// and the tests that need reproducible draws without <random>'s implementation-defined distributions.
// Host only.
#include <cstdint>

namespace maif::golden {

struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
  double symmetric(double a) { return a * (2.0 * uniform() - 1.0); }
  // An integer uniform in [-bound, bound] (modulo bias below 2^-32 for the bounds used).
  std::int32_t raw(std::int32_t bound) {
    return static_cast<std::int32_t>(static_cast<std::int64_t>(next() % (2ull * std::uint64_t(bound) + 1)) - bound);
  }
};

}  // namespace maif::golden
