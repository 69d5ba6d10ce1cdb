// The simulators' random numbers: splitmix64, portable and deterministic on every platform
// (std::uniform_int_distribution is not the same across standard libraries).
#ifndef CAMRL_COMMON_ENV_RNG_H_
#define CAMRL_COMMON_ENV_RNG_H_

#include <cstdint>

namespace camrl::env {

inline std::uint64_t SplitMix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() { return SplitMix64(&state_); }
  // Uniform integer in [lo, hi). REQUIRES: lo < hi.
  int Uniform(int lo, int hi) {
    unsigned __int128 m = static_cast<unsigned __int128>(Next()) * static_cast<std::uint64_t>(hi - lo);
    return lo + static_cast<int>(m >> 64);
  }
  // Uniform real in [lo, hi) from the top 53 bits (lo == hi gives lo).
  double UniformReal(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(Next() >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

}  // namespace camrl::env

#endif  // CAMRL_COMMON_ENV_RNG_H_
