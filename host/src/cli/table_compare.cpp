// strapcal host — rate table against hand turns for the report (table_compare.hpp).
#include "cli/table_compare.hpp"

#include <cmath>
#include <cstdio>

#include "sim/sim.hpp"

namespace sc::cli {

std::vector<sc::report::GyroComparisonRow> hand_turn_comparison(const sc::fit::FitResult &table,
                                                                double lat_deg, std::string *note) {
  sc::sim::Config cfg;
  cfg.rate_hz = table.rate_hz > 0 ? table.rate_hz : 100.0;
  cfg.lat_deg = lat_deg;
  cfg.g_mps2 = table.g_mps2;
  cfg.seed = 1;
  const double rt = std::sqrt(cfg.rate_hz);
  for (int i = 0; i < 3; ++i) {
    cfg.noise.acc.white[i] = table.acc_noise_mps2[i] / rt;
    cfg.noise.gyr.white[i] = table.gyr_noise_rad_s[i] / rt;
  }
  sc_params_t truth = table.params;
  truth.t_min_degc = -40;  // the simulated session is at 25 degC
  truth.t_max_degc = 85;
  const auto sim = sc::sim::simulate(truth, sc::sim::default_plan(), cfg);
  sc::fit::FitOptions o;
  o.has_lat = true;
  o.lat_deg = lat_deg;
  o.g_mps2 = table.g_mps2;
  o.acc_lsb_mps2 = truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = truth.gyr.lsb_weight;
  const sc::fit::FitResult hand = sc::fit::fit_session(sim.session, o);
  std::vector<sc::report::GyroComparisonRow> rows;
  for (const auto &e : table.entries) {
    if (e.id.triad != sc::fit::ParamId::Triad::Gyr || !e.fitted) continue;
    if (e.id.kind != sc::fit::ParamId::Kind::Matrix &&
        !(e.id.kind == sc::fit::ParamId::Kind::Bias && e.id.j == 0))
      continue;
    for (const auto &h : hand.entries)
      if (h.name == e.name) {
        sc::report::GyroComparisonRow r;
        r.name = e.name;
        r.unit = e.unit;
        r.value = e.value;
        r.sigma = e.sigma;
        r.hand_value = h.value;
        r.hand_sigma = h.fitted ? h.sigma : NAN;
        rows.push_back(r);
      }
  }
  if (note) {
    char b[320];
    std::snprintf(b, sizeof b,
                  "Hand turns: the usual hand procedure (simulate --plan default, 18 poses) of "
                  "this unit as the rate table found it, simulated with the white noise measured "
                  "on this session's rests (gyro %.3g rad/s per sample at %.4g Hz) and the "
                  "simulator's default bias instability, fitted by the scalar method.",
                  table.gyr_noise_rad_s[0], cfg.rate_hz);
    *note = std::string(b) +
            " Its values are a simulation's (they scatter about this unit's); its sigmas are "
            "what hand turns give for a unit with this noise. Sigma ratio: hand turns / table.";
  }
  return rows;
}

}  // namespace sc::cli
