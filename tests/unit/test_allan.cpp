// Allan deviation (host/src/noise/allan.*): exact values on series with closed-form Allan
// deviations, chi-square intervals against tabulated quantiles, input errors, the CSV round
// trip, and the noise terms recovered from a simulated session inside their intervals.
// (The 1e-9 agreement with allantools is tests/allan/stage.cmake.)
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "expect_error_code.hpp"
#include "io/error.hpp"
#include "noise/allan.hpp"
#include "sim/sim.hpp"

namespace {

using sc::noise::AllanOptions;
using sc::noise::overlapping_adev;
using sc::noise::tau_factors;

// y alternating +a, -a: the phase is 0, a dt, 0, a dt ..., so the second difference is +-2 a dt
// at m = 1 (adev = sqrt(2) a) and 0 at every even m.
TEST(Allan, AlternatingSeriesExact) {
  std::vector<double> y(1000);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = (i % 2 ? -0.3 : 0.3);
  const auto p = overlapping_adev(y, 50.0, {1, 2, 4});
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0].adev, std::sqrt(2.0) * 0.3, 1e-12);
  EXPECT_NEAR(p[0].tau_s, 0.02, 1e-15);
  EXPECT_EQ(p[0].n_terms, 1001u - 2u);
  EXPECT_NEAR(p[1].adev, 0.0, 1e-12);
  EXPECT_NEAR(p[2].adev, 0.0, 1e-12);
}

// A rate ramp y = R t has adev = R tau / sqrt(2) exactly at every tau (IEEE 952 annex C),
// whatever the offset: the mean removal only takes a straight line out of the phase.
TEST(Allan, RateRampExact) {
  const double fs = 10.0, r = 2e-3;
  std::vector<double> y(4096);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = 5.0 + r * static_cast<double>(i) / fs;
  const auto p = overlapping_adev(y, fs, {1, 3, 16, 100, 1000});
  for (const auto &q : p) EXPECT_NEAR(q.adev / (r * q.tau_s / std::sqrt(2.0)), 1.0, 1e-9);
}

// White rate noise of sd s: adev(tau) = s / sqrt(m); the 95 % intervals hold it.
TEST(Allan, WhiteNoiseInsideIntervals) {
  std::mt19937_64 g(7);
  std::normal_distribution<double> nd(0.0, 0.01);
  std::vector<double> y(100000);
  for (auto &v : y) v = 1.0 + nd(g);
  const auto ms = tau_factors(y.size(), AllanOptions{});
  const auto p = overlapping_adev(y, 100.0, ms, 0.95);
  int outside = 0;
  for (const auto &q : p) {
    const double truth = 0.01 / std::sqrt(static_cast<double>(q.m));
    EXPECT_LT(q.lo, q.adev);
    EXPECT_GT(q.hi, q.adev);
    if (truth < q.lo || truth > q.hi) ++outside;
  }
  EXPECT_LE(outside, 1) << "of " << p.size();
  EXPECT_NEAR(p[0].adev, 0.01, 0.01 * 0.01);
}

// edf = N/m - 1 (IEEE 952 annex C) and the interval from chi-square quantiles:
// chi2(0.025; 10) = 3.2470, chi2(0.975; 10) = 20.4832 (Abramowitz & Stegun table 26.8).
TEST(Allan, ChiSquareInterval) {
  std::vector<double> y = {1, 2, 0, 3, 1, 2, 5, 1, 0, 2, 1};
  const auto p = overlapping_adev(y, 1.0, {1}, 0.95);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_DOUBLE_EQ(p[0].edf, 10.0);
  EXPECT_NEAR(p[0].lo / p[0].adev, std::sqrt(10.0 / 20.4832), 1e-4);
  EXPECT_NEAR(p[0].hi / p[0].adev, std::sqrt(10.0 / 3.2470), 1e-4);
}

TEST(Allan, TauFactorsObeyStopRule) {
  AllanOptions o;
  const auto oct = tau_factors(10000, o);
  ASSERT_FALSE(oct.empty());
  EXPECT_EQ(oct.front(), 1u);
  for (std::size_t i = 1; i < oct.size(); ++i) EXPECT_EQ(oct[i], 2 * oct[i - 1]);
  EXPECT_LE(oct.back() * o.min_clusters, 10000u);
  EXPECT_GT(oct.back() * 2 * o.min_clusters, 10000u);
  o.spacing = sc::noise::TauSpacing::Dense;
  const auto dense = tau_factors(10000, o);
  EXPECT_GT(dense.size(), 3 * oct.size());
  for (std::size_t i = 1; i < dense.size(); ++i) EXPECT_GT(dense[i], dense[i - 1]);
  EXPECT_TRUE(tau_factors(2, AllanOptions{}).empty());
}

TEST(Allan, BadInputIsAnError) {
  EXPECT_ERROR_CODE(overlapping_adev({1.0, 2.0}, 1.0, {1}), sc::ErrorCode::BadInput);
  std::vector<double> y(100, 1.0);
  EXPECT_ERROR_CODE(overlapping_adev(y, 0.0, {1}), sc::ErrorCode::BadInput);
  EXPECT_ERROR_CODE(overlapping_adev(y, 1.0, {0}), sc::ErrorCode::BadInput);
  EXPECT_ERROR_CODE(overlapping_adev(y, 1.0, {51}),
                    sc::ErrorCode::BadInput);  // 2m must stay below N + 1
  y[40] = std::nan("");
  EXPECT_ERROR_CODE(overlapping_adev(y, 1.0, {1}), sc::ErrorCode::BadInput);
  y[40] = INFINITY;
  EXPECT_ERROR_CODE(overlapping_adev(y, 1.0, {1}), sc::ErrorCode::BadInput);
}

// Round trip with the simulator: a static session with white noise N and bias random walk K
// on every axis (no bias instability, no quantisation) must give the random-walk slope read at
// tau = 1 s and the rate-random-walk slope read at tau = 3 s inside their 95 % intervals, and
// must report quantization, bias instability (no flat region) and rate ramp as not found.
TEST(Allan, SimulatorRoundTrip) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = 42;
  cfg.noise = sc::sim::no_noise();
  const double n_acc = 7e-4, k_acc = 2e-4;  // m/s^2/sqrt(Hz), m/s^2/sqrt(s): crossover ~6 s
  const double n_gyr = 7e-5, k_gyr = 2e-5;  // rad/s/sqrt(Hz), rad/s/sqrt(s)
  for (int a = 0; a < 3; ++a) {
    cfg.noise.acc.white[a] = n_acc;
    cfg.noise.acc.bias_random_walk[a] = k_acc;
    cfg.noise.gyr.white[a] = n_gyr;
    cfg.noise.gyr.bias_random_walk[a] = k_gyr;
  }
  sc_params_t truth;
  sc_params_identity(&truth, 1e-3, 1e-4);  // weights: counts * weight = physical exactly
  const auto res = sc::sim::simulate(truth, sc::sim::static_plan(2000.0), cfg);
  AllanOptions opt;
  opt.confidence = 0.95;
  const auto r =
      sc::noise::analyse_session(res.session, opt, truth.acc.lsb_weight, truth.gyr.lsb_weight);
  ASSERT_EQ(r.curves.size(), 6u);
  EXPECT_NEAR(r.rate_hz, 100.0, 1e-6);
  for (const auto &c : r.curves) {
    SCOPED_TRACE(c.name);
    const bool acc = c.name.rfind("acc", 0) == 0;
    EXPECT_EQ(c.unit, acc ? "m/s^2" : "rad/s");
    const auto &t = c.terms;
    ASSERT_TRUE(t.random_walk.found) << t.random_walk.note;
    ASSERT_TRUE(t.rate_random_walk.found) << t.rate_random_walk.note;
    const double n = acc ? n_acc : n_gyr, k = acc ? k_acc : k_gyr;
    EXPECT_LE(t.random_walk.lo, n);
    EXPECT_GE(t.random_walk.hi, n);
    EXPECT_LE(t.rate_random_walk.lo, k);
    EXPECT_GE(t.rate_random_walk.hi, k);
    EXPECT_NEAR(t.random_walk.value / n, 1.0, 0.05);
    EXPECT_NEAR(t.rate_random_walk.value / k, 1.0, 0.5);
    EXPECT_DOUBLE_EQ(t.random_walk.tau_s, 1.0);
    EXPECT_DOUBLE_EQ(t.rate_random_walk.tau_s, 3.0);
    EXPECT_FALSE(t.quantization.found) << t.quantization.note;
    EXPECT_FALSE(t.bias_instability.found) << t.bias_instability.note;
    EXPECT_FALSE(t.rate_ramp.found) << t.rate_ramp.note;
  }
  // The consumers' view: densities in SI, gates from them.
  const auto nm = sc::noise::noise_model(r);
  EXPECT_NEAR(nm.gyr_density_rad_s[1] / n_gyr, 1.0, 0.05);
  EXPECT_NEAR(nm.acc_random_walk_mps2[2] / k_acc, 1.0, 0.5);
  EXPECT_GT(nm.gyr_mean_sigma_rad_s(0, 10.0), n_gyr / std::sqrt(10.0) * 0.9);
  const auto sn = sc::sim::noise_from_allan(nm);
  EXPECT_DOUBLE_EQ(sn.gyr.white[1], nm.gyr_density_rad_s[1]);

  // CSV round trip keeps every number.
  const auto back = sc::noise::allan_from_csv(sc::noise::allan_to_csv(r), "mem");
  ASSERT_EQ(back.curves.size(), 6u);
  EXPECT_DOUBLE_EQ(back.rate_hz, r.rate_hz);
  EXPECT_EQ(back.n_samples, r.n_samples);
  for (std::size_t i = 0; i < 6; ++i) {
    ASSERT_EQ(back.curves[i].points.size(), r.curves[i].points.size());
    for (std::size_t j = 0; j < r.curves[i].points.size(); ++j) {
      EXPECT_DOUBLE_EQ(back.curves[i].points[j].adev, r.curves[i].points[j].adev);
      EXPECT_DOUBLE_EQ(back.curves[i].points[j].hi, r.curves[i].points[j].hi);
    }
    EXPECT_EQ(back.curves[i].terms.random_walk.found, r.curves[i].terms.random_walk.found);
    EXPECT_DOUBLE_EQ(back.curves[i].terms.random_walk.value, r.curves[i].terms.random_walk.value);
    EXPECT_EQ(back.curves[i].terms.bias_instability.note, r.curves[i].terms.bias_instability.note);
  }
}

// A flicker-like floor (sum of Gauss-Markov processes, the simulator's model) is found as
// bias instability, and B comes out near the simulated value.
TEST(Allan, BiasInstabilityFloor) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = 3;
  cfg.noise = sc::sim::no_noise();
  for (int a = 0; a < 3; ++a) {
    cfg.noise.gyr.white[a] = 3e-5;
    cfg.noise.gyr.bias_instability[a] = 2e-4;
  }
  cfg.noise.bi_tau_min_s = 0.1;
  cfg.noise.bi_tau_max_s = 100.0;
  sc_params_t truth;
  sc_params_identity(&truth, 1e-3, 1e-5);
  const auto res = sc::sim::simulate(truth, sc::sim::static_plan(3000.0), cfg);
  const auto r = sc::noise::analyse_session(res.session, AllanOptions{}, truth.acc.lsb_weight,
                                            truth.gyr.lsb_weight);
  for (int k = 3; k < 6; ++k) {
    const auto &b = r.curves[static_cast<std::size_t>(k)].terms.bias_instability;
    SCOPED_TRACE(r.curves[static_cast<std::size_t>(k)].name);
    EXPECT_TRUE(b.found) << b.note;
    EXPECT_NEAR(b.value / 2e-4, 1.0, 0.3);
  }
}

TEST(Allan, CsvErrors) {
  EXPECT_ERROR_CODE(sc::noise::allan_from_csv("", "e"), sc::ErrorCode::BadInput);
  EXPECT_ERROR_CODE(sc::noise::allan_from_csv("# strapcal-allan/1\nfoo\n", "e"),
                    sc::ErrorCode::BadInput);
  EXPECT_THROW(sc::noise::allan_from_csv("# strapcal-allan/1\nrecord,axis,name,unit,tau_s,m,"
                                         "n_terms,value,edf,lo,hi,found,note\nadev,x,adev,u,1\n",
                                         "e"),
               sc::Error);
}

}  // namespace
