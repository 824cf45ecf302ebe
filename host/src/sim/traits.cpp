// strapcal host — simulator internals: hand tremor and offset-binary counts (traits.hpp).
#include "io/constants.hpp"
#include "sim/traits.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "io/error.hpp"
#include "sim/sim.hpp"

namespace sc::sim {

namespace detail {

namespace {}  // namespace

Tremor::Tremor(std::uint64_t seed) {
  std::mt19937_64 eng(seed);
  // 53-bit uniforms on the standard-fixed engine sequence (no std:: distribution).
  auto uniform = [&eng] { return static_cast<double>(eng() >> 11) * 0x1.0p-53; };
  for (int i = 0; i < 3; ++i) {
    double p2 = 0;
    for (int m = 0; m < kComp; ++m) {
      amp[i][m] = 0.5 + 0.5 * uniform();
      omega[i][m] = 2 * kPi * (kTremorMinHz + (kTremorMaxHz - kTremorMinHz) * uniform());
      phase[i][m] = 2 * kPi * uniform();
      p2 += 0.5 * amp[i][m] * amp[i][m];
    }
    for (int m = 0; m < kComp; ++m) amp[i][m] /= std::sqrt(p2);
  }
}

void Tremor::at(double t, double t0, double t1, double rms, double th[3], double dth[3]) const {
  const double D = t1 - t0;
  const double fade = std::min(kTremorFadeS, 0.25 * D);
  double e = 1, de = 0;
  const double x = t - t0, y = t1 - t;
  if (x < fade) {
    e = 0.5 * (1 - std::cos(kPi * x / fade));
    de = 0.5 * kPi / fade * std::sin(kPi * x / fade);
  } else if (y < fade) {
    e = 0.5 * (1 - std::cos(kPi * y / fade));
    de = -0.5 * kPi / fade * std::sin(kPi * y / fade);
  }
  for (int i = 0; i < 3; ++i) {
    double v = 0, dv = 0;
    for (int m = 0; m < kComp; ++m) {
      const double a = omega[i][m] * t + phase[i][m];
      v += amp[i][m] * std::sin(a);
      dv += amp[i][m] * omega[i][m] * std::cos(a);
    }
    th[i] = rms * e * v;
    dth[i] = rms * (de * v + e * dv);
  }
}

void right_jacobian_times(const double th[3], const double v[3], double out[3]) {
  const double a2 = th[0] * th[0] + th[1] * th[1] + th[2] * th[2];
  const double a = std::sqrt(a2);
  double c1, c2;  // (1 - cos a) / a^2, (a - sin a) / a^3
  if (a < 1e-2) {
    c1 = 0.5 - a2 / 24.0;
    c2 = 1.0 / 6.0 - a2 / 120.0;
  } else {
    c1 = (1 - std::cos(a)) / a2;
    c2 = (a - std::sin(a)) / (a2 * a);
  }
  const double tv[3] = {th[1] * v[2] - th[2] * v[1], th[2] * v[0] - th[0] * v[2],
                        th[0] * v[1] - th[1] * v[0]};
  const double ttv[3] = {th[1] * tv[2] - th[2] * tv[1], th[2] * tv[0] - th[0] * tv[2],
                         th[0] * tv[1] - th[1] * tv[0]};
  for (int i = 0; i < 3; ++i) out[i] = v[i] - c1 * tv[i] + c2 * ttv[i];
}

}  // namespace detail

void to_offset_binary(Session &s, int acc_bits, int gyr_bits) {
  if (s.acc_unit != AccUnit::Lsb || s.gyr_unit != GyrUnit::Lsb)
    throw Error("offset binary: the session is not in counts");
  if (acc_bits < 2 || acc_bits > 32 || gyr_bits < 2 || gyr_bits > 32)
    throw Error("offset binary: bit widths must be 2..32");
  const double ha = std::ldexp(1.0, acc_bits - 1), hg = std::ldexp(1.0, gyr_bits - 1);
  for (Sample &x : s.samples)
    for (int i = 0; i < 3; ++i) {
      if (!(x.acc[i] >= -ha && x.acc[i] < ha) || !(x.gyr[i] >= -hg && x.gyr[i] < hg))
        throw Error("offset binary: a count is outside the bit width");
      x.acc[i] += ha;
      x.gyr[i] += hg;
    }
}

}  // namespace sc::sim
