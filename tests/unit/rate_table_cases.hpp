// The side-by-side case of the rate-table tests and benchmark: ONE simulated unit (the truth
// drawn from the seed) calibrated twice, by hand turns (the default plan, fitted by the scalar
// method) and by a rate table (sim/plans_table.hpp, fitted from the known rates), and the gyro
// figures of each against the truth.
#pragma once

#include <cmath>
#include <cstdint>

#include "fit/fit.hpp"
#include "sim/plans_table.hpp"
#include "sim/sim.hpp"

namespace sc::test {

inline sc::sim::Config table_config(std::uint64_t seed) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = seed;
  cfg.lat_deg = 45.0;
  return cfg;
}

// As a user fits: the datasheet weights, the latitude and gravity given.
inline sc::fit::FitOptions table_options(const sc_params_t &truth, double g_mps2) {
  sc::fit::FitOptions o;
  o.has_lat = true;
  o.lat_deg = 45.0;
  o.g_mps2 = g_mps2;
  o.acc_lsb_mps2 = truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = truth.gyr.lsb_weight;
  return o;
}

struct GyroErrors {
  double scale_rms_ppm = 0;        // rms over the axes of M_g(i,i) / truth - 1
  double misalign_rms_mrad = 0;    // rms over the 6 off-diagonal terms of M_g - truth
  double scale_sigma_rms_ppm = 0;  // rms of the diagonal's stated sigmas, relative
  double misalign_sigma_rms_mrad = 0;
};

inline GyroErrors gyro_errors(const sc::fit::FitResult &f, const sc_params_t &truth) {
  GyroErrors e;
  double s2 = 0, m2 = 0, ss2 = 0, ms2 = 0;
  for (const auto &en : f.entries) {
    if (en.id.triad != sc::fit::ParamId::Triad::Gyr || en.id.kind != sc::fit::ParamId::Kind::Matrix)
      continue;
    const double t = truth.gyr.m[en.id.i][en.id.j];
    const double v = f.params.gyr.m[en.id.i][en.id.j];
    if (en.id.i == en.id.j) {
      s2 += std::pow((v / t - 1.0) * 1e6, 2);
      ss2 += std::pow(en.sigma / t * 1e6, 2);
    } else {
      m2 += std::pow((v - t) * 1e3, 2);
      ms2 += std::pow(en.sigma * 1e3, 2);
    }
  }
  e.scale_rms_ppm = std::sqrt(s2 / 3);
  e.misalign_rms_mrad = std::sqrt(m2 / 6);
  e.scale_sigma_rms_ppm = std::sqrt(ss2 / 3);
  e.misalign_sigma_rms_mrad = std::sqrt(ms2 / 6);
  return e;
}

struct RateTableCase {
  sc_params_t truth{};
  sc::fit::FitResult table_fit, hand_fit;
};

inline RateTableCase run_rate_table_case(std::uint64_t seed) {
  RateTableCase c;
  const sc::sim::Config cfg = table_config(seed);
  c.truth = sc::sim::random_unit(seed, cfg.sensor);
  sc::sim::RateTableOptions to;
  to.seed = seed;
  const auto t = sc::sim::simulate_rate_table(c.truth, sc::sim::make_rate_table_plan(to), cfg);
  c.table_fit = sc::fit::fit_session(t.session, table_options(c.truth, t.g_mps2));
  const auto h = sc::sim::simulate(c.truth, sc::sim::default_plan(), cfg);
  c.hand_fit = sc::fit::fit_session(h.session, table_options(c.truth, h.g_mps2));
  return c;
}

}  // namespace sc::test
