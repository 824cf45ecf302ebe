// strapcal host — simulator internals: the hand-tremor waveform and the body rate of a perturbed
// attitude (Segment::tremor_rms_rad; docs/formats.md, "Hand tremor and logger traits").
// to_offset_binary (sim.hpp) is defined in traits.cpp too.
#pragma once

#include <cstdint>

namespace sc::sim::detail {

// Per body axis a sum of kComp sinusoids of unit total rms, frequencies uniform in
// kTremorMinHz..kTremorMaxHz, random phases and amplitudes (drawn from `seed`).
struct Tremor {
  static constexpr int kComp = 4;
  double amp[3][kComp], omega[3][kComp], phase[3][kComp];
  explicit Tremor(std::uint64_t seed);
  // Rotation vector theta (rad) and its time derivative (rad/s) at time t inside the rest
  // [t0, t1) of tremor rms `rms` (rad), faded in and out over kTremorFadeS.
  void at(double t, double t0, double t1, double rms, double th[3], double dth[3]) const;
};

// out = Jr(theta) v: the body rate of q0 (x) Exp(theta(t)) for v = theta' (right Jacobian of
// SO(3)).
void right_jacobian_times(const double th[3], const double v[3], double out[3]);

}  // namespace sc::sim::detail
