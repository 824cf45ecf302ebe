// strapcal host — small helpers shared by the simulator's sources (not part of its interface).
#pragma once

#include <cmath>

namespace sc::sim::detail {

// out = in / |in|; false (out untouched) when |in| is zero, tiny or not finite.
inline bool normalise3(const double in[3], double out[3]) {
  const double n = std::sqrt(in[0] * in[0] + in[1] * in[1] + in[2] * in[2]);
  if (!(n > 1e-12) || !std::isfinite(n)) return false;
  for (int i = 0; i < 3; ++i) out[i] = in[i] / n;
  return true;
}

}  // namespace sc::sim::detail
