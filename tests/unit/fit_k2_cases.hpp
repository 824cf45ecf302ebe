// Shared by test_fit_k2 and bench_k2: a simulated unit with the accelerometer K2 (and
// optionally G2) of sim::add_nonlinear_truth, calibrated on the default plan, and the
// normalised errors (estimate - truth) / sigma of its fitted K2.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fit/fit.hpp"
#include "sim/sim.hpp"

namespace sc::test {

struct K2Case {
  sc::sim::SimResult sim;
  sc::fit::FitResult fit;
};

inline sc::fit::FitOptions k2_fit_options(const sc::sim::SimResult &sim, double lat_deg) {
  sc::fit::FitOptions o;
  o.has_lat = true;
  o.lat_deg = lat_deg;
  o.acc_lsb_mps2 = sim.truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = sim.truth.gyr.lsb_weight;
  return o;
}

// The unit of `seed` with K2 drawn (0.1..1 mg/g^2 per axis, random sign) or set, the default
// plan (18 poses: faces, corners, edges), the noise of seed + 1000.
inline K2Case k2_case(std::uint64_t seed, const sc::sim::NonlinearTruth &nt = {},
                      const sc::sim::Plan &plan = sc::sim::default_plan()) {
  sc_params_t truth = sc::sim::random_unit(seed);
  sc::sim::add_nonlinear_truth(truth, seed, nt);
  sc::sim::Config cfg;
  cfg.seed = seed + 1000;
  K2Case c;
  c.sim = sc::sim::simulate(truth, plan, cfg);
  c.fit = sc::fit::fit_session(c.sim.session, k2_fit_options(c.sim, cfg.lat_deg));
  return c;
}

// What the static stage can see of a true G2 term: the trace-free part (per gyro axis the mean
// of the three squares' coefficients is a bias at |a| = g; docs/fit.md "Gyro G2").
inline double g2_tracefree(const sc_params_t &t, int i, int j) {
  const double *c = t.g_sens2_rad_s_per_mps2sq[i];
  return j < 3 ? c[j] - (c[0] + c[1] + c[2]) / 3.0 : c[j];
}

// (estimate - truth) / sigma of the fitted K2 terms (empty when K2 was held).
inline std::vector<double> k2_z(const K2Case &c) {
  std::vector<double> z;
  for (const auto &e : c.fit.entries)
    if (e.id.kind == sc::fit::ParamId::Kind::AccK2 && e.fitted && e.sigma > 0)
      z.push_back((e.value - c.sim.truth.acc_k2_s2_per_m[e.id.i]) / e.sigma);
  return z;
}

}  // namespace sc::test
