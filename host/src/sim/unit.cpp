// strapcal host — the simulator's units: a random unit's truth, the nominal count weights and
// the noise models (sim.hpp; docs/formats.md "Simulator").
#include <cmath>
#include <cstdio>
#include <cstring>

#include "io/constants.hpp"
#include "io/error.hpp"
#include "sc/image.h"
#include "sim/random.hpp"
#include "sim/sim.hpp"

namespace sc::sim {
namespace {

using detail::kUnitStream;
using detail::Normal;
using detail::splitmix64;

double draw_signed(Normal &rng, double lo, double hi) {
  const double mag = lo + (hi - lo) * rng.uniform();
  return rng.uniform() < 0.5 ? -mag : mag;
}

}  // namespace

double nominal_acc_weight_mps2(const SensorSpec &s) {
  return 2.0 * s.acc_range_g * kStandardGravity_mps2 / std::ldexp(1.0, s.acc_bits);
}
double nominal_gyr_weight_rad_s(const SensorSpec &s) {
  return 2.0 * s.gyr_range_dps * kRadPerDeg / std::ldexp(1.0, s.gyr_bits);
}

NoiseModel default_noise() {
  NoiseModel n;
  for (int i = 0; i < 3; ++i) {
    n.acc.white[i] = 70e-6 * kStandardGravity_mps2;             // 70 ug/sqrt(Hz)
    n.acc.bias_instability[i] = 20e-6 * kStandardGravity_mps2;  // 20 ug
    n.acc.bias_random_walk[i] = 1e-5;                           // m/s^2/sqrt(s)
    n.gyr.white[i] = 0.004 * kRadPerDeg;                        // 0.004 deg/s/sqrt(Hz)
    n.gyr.bias_instability[i] = 3.0 * kRadPerDeg / 3600.0;      // 3 deg/h
    n.gyr.bias_random_walk[i] = 5e-7;                           // rad/s/sqrt(s)
  }
  return n;
}

NoiseModel no_noise() {
  NoiseModel n;
  n.temp_white_degc = 0;
  n.quantise = false;
  return n;
}

sc_params_t random_unit(std::uint64_t seed, const SensorSpec &spec) {
  Normal rng(splitmix64(seed ^ splitmix64(kUnitStream)));
  sc_params_t p;
  sc_params_identity(&p, nominal_acc_weight_mps2(spec), nominal_gyr_weight_rad_s(spec));
  // Magnitudes (drawn uniformly between the bounds, random sign): docs/formats.md.
  const double acc_c[4][2] = {{0.05, 0.5}, {1e-4, 2e-3}, {1e-6, 2e-5}, {1e-8, 2e-7}};
  const double gyr_c[4][2] = {{2e-3, 2e-2}, {2e-5, 2e-4}, {2e-7, 2e-6}, {2e-9, 2e-8}};
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 4; ++k) {
      p.acc.bias[i][k] = draw_signed(rng, acc_c[k][0], acc_c[k][1]);
      p.gyr.bias[i][k] = draw_signed(rng, gyr_c[k][0], gyr_c[k][1]);
    }
    for (int j = 0; j < 3; ++j) {
      if (i == j) {
        p.acc.m[i][j] = 1.0 + draw_signed(rng, 1e-3, 1e-2);
        p.gyr.m[i][j] = 1.0 + draw_signed(rng, 1e-3, 1e-2);
      } else {
        p.acc.m[i][j] = j < i ? draw_signed(rng, 5e-4, 5e-3) : 0.0;  // lower-triangular
        p.gyr.m[i][j] = draw_signed(rng, 5e-4, 5e-3);
      }
      p.g_sens_rad_s_per_mps2[i][j] = draw_signed(rng, 2e-5, 2e-4);
    }
    p.acc.scale_tc[i][0] = draw_signed(rng, 2e-5, 2e-4);
    p.acc.scale_tc[i][1] = draw_signed(rng, 1e-7, 1e-6);
    p.gyr.scale_tc[i][0] = draw_signed(rng, 2e-5, 2e-4);
    p.gyr.scale_tc[i][1] = draw_signed(rng, 1e-7, 1e-6);
  }
  char serial[32];
  std::snprintf(serial, sizeof serial, "SIM-%llu", static_cast<unsigned long long>(seed));
  if (std::strlen(serial) > SC_SERIAL_LEN)
    std::snprintf(serial, sizeof serial, "SIM-%012llx",
                  static_cast<unsigned long long>(seed & 0xFFFFFFFFFFFFull));
  std::memset(p.serial, 0, sizeof p.serial);
  std::memcpy(p.serial, serial, std::strlen(serial));
  p.cal_id = 0;
  // Snap to the firmware formats so the truth is exactly what an image can carry.
  sc_cal_t cal;
  check(sc_cal_from_params(&p, &cal), "random unit: quantise to the firmware formats");
  // The terms the image does not carry (K2, G2, overload settings) come back 0
  // (sc_cal_to_params zeroes the set): add_nonlinear_truth sets K2 and G2 after this.
  sc_params_t q{};
  sc_cal_to_params(&cal, &q);
  return q;
}

}  // namespace sc::sim
