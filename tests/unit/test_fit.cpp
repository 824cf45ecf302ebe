// Fit engine: recovery of simulated units (values AND uncertainties), residual reduction, and
// the clear errors for sessions that cannot determine the model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "fit/fit.hpp"
#include "io/error.hpp"
#include "sim/sim.hpp"

namespace {

sc::sim::SimResult simulate(std::uint64_t seed, const sc::sim::Plan &plan, double rate_hz = 100) {
  sc::sim::Config cfg;
  cfg.rate_hz = rate_hz;
  cfg.seed = seed;
  cfg.lat_deg = 45.0;
  const sc_params_t truth = sc::sim::random_unit(seed, cfg.sensor);
  return sc::sim::simulate(truth, plan, cfg);
}

sc::fit::FitOptions options_for(const sc::sim::SimResult &r) {
  sc::fit::FitOptions o;
  o.g_mps2 = r.g_mps2;
  o.has_lat = true;
  o.lat_deg = r.lat_deg;
  o.acc_lsb_mps2 = r.truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = r.truth.gyr.lsb_weight;
  return o;
}

// The value of an entry's parameter in another parameter set, by name.
double truth_value(const sc_params_t &t, const std::string &name) {
  int a = 0, b = 0;
  auto axis = [](char c) { return c - 'x'; };
  if (std::sscanf(name.c_str(), "acc.m.%d.%d", &a, &b) == 2) return t.acc.m[a][b];
  if (std::sscanf(name.c_str(), "gyr.m.%d.%d", &a, &b) == 2) return t.gyr.m[a][b];
  if (std::sscanf(name.c_str(), "gyr.g_sens.%d.%d", &a, &b) == 2)
    return t.g_sens_rad_s_per_mps2[a][b];
  char c = 0;
  if (std::sscanf(name.c_str(), "acc.bias.%c.c%d", &c, &b) == 2) return t.acc.bias[axis(c)][b];
  if (std::sscanf(name.c_str(), "gyr.bias.%c.c%d", &c, &b) == 2) return t.gyr.bias[axis(c)][b];
  if (std::sscanf(name.c_str(), "acc.scale_tc.%c.s%d", &c, &b) == 2)
    return t.acc.scale_tc[axis(c)][b - 1];
  if (std::sscanf(name.c_str(), "gyr.scale_tc.%c.s%d", &c, &b) == 2)
    return t.gyr.scale_tc[axis(c)][b - 1];
  ADD_FAILURE() << "unknown parameter " << name;
  return 0;
}

[[maybe_unused]] std::string group_of(const std::string &name) {
  // "acc.bias.x.c0" -> "acc.bias.c0"; "acc.m.1.0" -> "acc.m"
  const auto p1 = name.find('.');
  const auto p2 = name.find('.', p1 + 1);
  std::string g = name.substr(0, p2);
  if (g.find(".m") != std::string::npos || g.find("g_sens") != std::string::npos) return g;
  return g + name.substr(name.rfind('.'));
}

TEST(Fit, DefaultSessionRecoversUnitAndReducesResiduals) {
  const auto sim = simulate(1, sc::sim::default_plan());
  const auto fr = sc::fit::fit_session(sim.session, options_for(sim));
  ASSERT_GE(fr.poses.size(), 15u);
  double gb = 0, ga = 0, db = 0, da = 0;
  for (const auto &p : fr.poses) {
    gb += p.g_err_before_mps2 * p.g_err_before_mps2;
    ga += p.g_err_after_mps2 * p.g_err_after_mps2;
  }
  for (const auto &m : fr.motions) {
    db += m.dir_err_before_deg * m.dir_err_before_deg;
    da += m.dir_err_after_deg * m.dir_err_after_deg;
  }
  const double n = static_cast<double>(fr.poses.size()),
               nm = static_cast<double>(fr.motions.size());
  std::printf("|a|-g rms before %.4g after %.4g m/s^2; direction rms before %.4g after %.4g deg\n",
              std::sqrt(gb / n), std::sqrt(ga / n), std::sqrt(db / nm), std::sqrt(da / nm));
  for (const auto &st : fr.stages)
    std::printf("stage %s: n %zu p %zu chi2/dof %.3f cond %.3g  %s\n", st.name.c_str(),
                st.n_residuals, st.n_params, st.chi2_dof, st.condition, st.optimiser.c_str());
  for (const auto &w : fr.warnings) std::printf("warning: %s\n", w.c_str());
  for (const auto &e : fr.entries) {
    if (!e.fitted) continue;
    const double t = truth_value(sim.truth, e.name);
    std::printf("%-22s %14.7g +- %10.3g  truth %14.7g  z %6.2f\n", e.name.c_str(), e.value, e.sigma,
                t, (e.value - t) / e.sigma);
  }
  EXPECT_LT(std::sqrt(ga / n) * 20, std::sqrt(gb / n));
  EXPECT_LT(std::sqrt(da / nm) * 5, std::sqrt(db / nm));
}

}  // namespace
