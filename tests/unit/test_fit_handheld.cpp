// Fit on the simulator's hand-procedure plan (sim::handheld_plan: short rests held in the hand
// with tremor, a logger's jitter and dropped samples): the uncertainties the fit states are
// honest there too -- per parameter group, the normalised error (fit - truth) / sigma over many
// seeds has |mean| < 0.5 and rms within 0.7..1.4, as on the default plan (test_fit.cpp).
// Every session goes through the whole front end (the static detector included).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "fit/fit.hpp"
#include "sim/sim.hpp"

namespace {

struct GroupStats {
  double sum = 0, sum2 = 0, max_abs = 0;
  int n = 0;
};

int n_seeds() {
  const char *s = std::getenv("SC_HANDHELD_SEEDS");
  return s ? std::atoi(s) : 60;
}

bool ho_tremor_off = false;
struct Run {
  sc::sim::Config cfg;
  sc::sim::SimResult sim;
};

Run simulate_handheld(std::uint64_t seed, bool initial_rest) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = seed;
  cfg.lat_deg = 45.0;
  cfg.jitter_frac = 0.3;  // a logger's timestamps
  cfg.drop_rate = 0.005;
  if (std::getenv("SC_WHITE"))
    for (int i = 0; i < 3; ++i) {
      cfg.noise.acc.bias_instability[i] = cfg.noise.acc.bias_random_walk[i] = 0;
      cfg.noise.gyr.bias_instability[i] = cfg.noise.gyr.bias_random_walk[i] = 0;
    }
  if (std::getenv("SC_NOTREMOR")) ho_tremor_off = true;
  sc::sim::HandheldOptions ho;
  ho.seed = seed;
  ho.initial_rest = initial_rest;
  if (ho_tremor_off) ho.tremor_rms_mrad = ho.hand_tremor_rms_mrad = 0;
  return {cfg, sc::sim::simulate(sc::sim::random_unit(seed, cfg.sensor), sc::sim::handheld_plan(ho),
                                 cfg)};
}

sc::fit::FitOptions options_for(const sc::sim::SimResult &r, const sc::sim::Config &cfg) {
  sc::fit::FitOptions o;
  o.g_mps2 = r.g_mps2;
  o.has_lat = true;
  o.lat_deg = r.lat_deg;
  o.acc_lsb_mps2 = r.truth.acc.lsb_weight;  // M compares with the truth about the same weight
  o.gyr_lsb_rad_s = r.truth.gyr.lsb_weight;
  o.t_ref_degc = r.truth.t_ref_degc;
  // The bias instability as `strapcal allan` reads it from a long static recording of the unit
  // (the simulator's own figure; test_fit.cpp's default plan runs without it).
  o.acc_bias_instability_mps2 = cfg.noise.acc.bias_instability[0];
  o.gyr_bias_instability_rad_s = cfg.noise.gyr.bias_instability[0];
  return o;
}

std::map<std::string, GroupStats> recovery(int seeds, std::uint64_t seed0, bool initial_rest) {
  std::map<std::string, GroupStats> g;
  int fitted = 0;
  for (int k = 0; k < seeds; ++k) {
    const std::uint64_t seed = seed0 + static_cast<std::uint64_t>(k);
    const auto run = simulate_handheld(seed, initial_rest);
    const auto &sim = run.sim;
    sc::fit::FitResult fr;
    try {
      fr = sc::fit::fit_session(sim.session, options_for(sim, run.cfg));
    } catch (const std::exception &e) {
      ADD_FAILURE() << "seed " << seed << ": " << e.what();
      continue;
    }
    ++fitted;
    for (const auto &e : fr.entries) {
      if (!e.fitted) continue;
      const double z = (e.value - e.id.in(sim.truth)) / e.sigma;
      if (std::getenv("SC_HANDHELD_VERBOSE") && std::abs(z) > 3)
        std::printf("seed %llu %-20s z %6.2f\n", static_cast<unsigned long long>(seed),
                    e.name.c_str(), z);
      auto &s = g[e.id.group()];
      s.sum += z;
      s.sum2 += z * z;
      s.max_abs = std::max(s.max_abs, std::abs(z));
      ++s.n;
    }
  }
  std::printf("%d of %d sessions fitted\n", fitted, seeds);
  for (const auto &[name, s] : g)
    std::printf("%-20s n %4d  mean z %6.3f  rms z %6.3f\n", name.c_str(), s.n, s.sum / s.n,
                std::sqrt(s.sum2 / s.n));
  return g;
}

void expect_honest(const std::map<std::string, GroupStats> &g, int units) {
  EXPECT_FALSE(g.empty());
  for (const auto &[name, s] : g) {
    if (name == "acc.k2") {
      // K2 is installed only where it improves the held-out prediction (docs/fit.md "Terms only
      // where they pay"), and these units have none: the installed ones are selected, their
      // normalised errors large by construction. Checked: how often, and how far.
      EXPECT_LE(s.n, 3 * std::max(1, units / 10)) << "K2 installed on over 10 % of units";
      EXPECT_LT(s.max_abs, 4.5) << name;
      continue;
    }
    const double rms = std::sqrt(s.sum2 / s.n);
    EXPECT_LT(std::abs(s.sum / s.n), 0.5) << name;
    EXPECT_GT(rms, 0.7) << name;
    EXPECT_LT(rms, 1.4) << name;
  }
}

}  // namespace

TEST(FitHandheld, UncertaintiesHonest) { expect_honest(recovery(n_seeds(), 500, true), n_seeds()); }

// No initial rest: the gyro bias comes from the poses alone.
TEST(FitHandheld, UncertaintiesHonestWithoutInitialRest) {
  expect_honest(recovery(n_seeds(), 700, false), n_seeds());
}
