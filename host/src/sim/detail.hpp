// strapcal host — small helpers shared by the simulator's sources (not part of its interface).
#pragma once

#include <cmath>

#include "io/constants.hpp"

namespace sc::sim::detail {

// out = in / |in|; false (out untouched) when |in| is zero, tiny or not finite.
inline bool normalise3(const double in[3], double out[3]) {
  const double n = std::sqrt(in[0] * in[0] + in[1] * in[1] + in[2] * in[2]);
  if (!(n > 1e-12) || !std::isfinite(n)) return false;
  for (int i = 0; i < 3; ++i) out[i] = in[i] / n;
  return true;
}

// Spin profile (sim.hpp, Segment::Kind::Spin) at tau into a segment of duration D: rate R held
// between ramps of length Rm, rate R (1 - cos(pi tau / Rm)) / 2 on the way up (mirrored down).
inline void spin_profile(double R, double Rm, double D, double tau, double &phi, double &rate) {
  auto up = [&](double x, double &p, double &r) {  // 0 <= x <= Rm
    if (Rm <= 0) {
      p = 0;
      r = R;
      return;
    }
    p = R * (0.5 * x - Rm / (2 * kPi) * std::sin(kPi * x / Rm));
    r = 0.5 * R * (1.0 - std::cos(kPi * x / Rm));
  };
  const double total = R * (D - Rm);
  if (tau < Rm) {
    up(tau, phi, rate);
  } else if (tau > D - Rm) {
    up(D - tau, phi, rate);
    phi = total - phi;
  } else {
    phi = 0.5 * R * Rm + R * (tau - Rm);
    rate = R;
  }
}

}  // namespace sc::sim::detail
