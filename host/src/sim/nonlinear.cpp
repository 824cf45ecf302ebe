// strapcal host — the simulator's nonlinear truth terms (sim.hpp, "nonlinear truth terms"):
// accelerometer K2 and the gyro's quadratic g-sensitivity G2, drawn or set, and the exact
// inverse of the K2 compensation used by simulate().
#include <cmath>
#include <random>

#include "io/constants.hpp"
#include "io/error.hpp"
#include "sim/sim.hpp"

namespace sc::sim {

namespace {

constexpr double kG0 = SC_STANDARD_GRAVITY_MPS2;
constexpr double kDegPerHour = kRadPerDeg / 3600.0;

// A stream of its own (not the unit draw's): adding these terms leaves every other term of a
// drawn unit, and the noise, exactly as they were.
constexpr std::uint64_t kNonlinearStream = 0x6b32673273747265ull;

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

double uniform(std::mt19937_64 &e) { return static_cast<double>(e() >> 11) * 0x1.0p-53; }

}  // namespace

double acc_k2_s2_per_m_from_mg_per_g2(double mg_per_g2) { return mg_per_g2 * 1e-3 / kG0; }

double g_sens2_from_dph_per_g2(double dph_per_g2) { return dph_per_g2 * kDegPerHour / (kG0 * kG0); }

void add_nonlinear_truth(sc_params_t &p, std::uint64_t seed, const NonlinearTruth &o) {
  std::mt19937_64 e(mix(seed ^ mix(kNonlinearStream)));
  for (int i = 0; i < SC_AXES; ++i) {
    double k2 = 0;
    if (std::isnan(o.acc_k2_mg_per_g2)) {
      if (!(o.acc_k2_min_mg_per_g2 >= 0) || !(o.acc_k2_max_mg_per_g2 >= o.acc_k2_min_mg_per_g2))
        throw Error("simulate: the K2 range must satisfy 0 <= min <= max");
      const double mag =
          o.acc_k2_min_mg_per_g2 + uniform(e) * (o.acc_k2_max_mg_per_g2 - o.acc_k2_min_mg_per_g2);
      k2 = uniform(e) < 0.5 ? -mag : mag;
    } else {
      k2 = o.acc_k2_mg_per_g2;
    }
    p.acc_k2_s2_per_m[i] = acc_k2_s2_per_m_from_mg_per_g2(k2);
  }
  for (int i = 0; i < SC_AXES; ++i)
    for (int k = 0; k < SC_GSENS2_TERMS; ++k) {
      const double u = uniform(e);  // drawn even for 0, so K2 does not depend on the G2 option
      p.g_sens2_rad_s_per_mps2sq[i][k] = g_sens2_from_dph_per_g2((2 * u - 1) * o.gyr_g2_dph_per_g2);
    }
}

// u with u - k2 u^2 = n, the root that tends to n as k2 -> 0: u = 2 n / (1 + sqrt(1 - 4 k2 n)).
double acc_k2_inverse(double n, double k2) {
  const double d = 1.0 - 4.0 * k2 * n;
  if (!(d >= 0))
    throw Error("simulate: the truth's K2 (" + std::to_string(k2) +
                " s^2/m) has no inverse at a specific force of " + std::to_string(n) +
                " m/s^2 (1 - 4 K2 n < 0)");
  return 2.0 * n / (1.0 + std::sqrt(d));
}

}  // namespace sc::sim
