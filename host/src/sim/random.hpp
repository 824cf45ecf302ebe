// strapcal host — simulator internals: the normal deviates and the seed streams every random
// draw of the simulator comes from (not part of sim.hpp).
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace sc::sim::detail {

// Normal deviates: Marsaglia's polar form of the Box-Muller transform on 53-bit uniforms of a
// std::mt19937_64 (whose output sequence is fixed by the standard), so the stream does not depend
// on the standard library's normal_distribution. Both values of each pair are used; the polar
// form needs one log and one sqrt per pair and no sin/cos (about 1.27 uniform pairs per pair).
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : eng_(seed) {}
  double operator()() {
    if (have_) {
      have_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = static_cast<double>(eng_() >> 11) * 0x1.0p-52 - 1.0;  // [-1, 1)
      v = static_cast<double>(eng_() >> 11) * 0x1.0p-52 - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    have_ = true;
    return u * f;
  }
  double uniform() { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 eng_;
  double spare_ = 0;
  bool have_ = false;
};

// Independent streams for the unit draw and the noise: the seed mixed with distinct constants
// through splitmix64 (a bijection, so distinct seeds stay distinct).
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
constexpr std::uint64_t kUnitStream = 0x756E6974ull;    // "unit"
constexpr std::uint64_t kNoiseStream = 0x6E6F6973ull;   // "nois"
constexpr std::uint64_t kTimeStream = 0x74696D65ull;    // "time": jitter and dropped samples
constexpr std::uint64_t kTremorStream = 0x7472656Dull;  // "trem": tremor waveform

}  // namespace sc::sim::detail
