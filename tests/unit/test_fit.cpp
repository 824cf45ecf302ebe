// Fit engine: recovery of simulated units (values AND uncertainties), residual reduction, and
// the clear errors for sessions that cannot determine the model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <algorithm>
#include <array>
#include <map>
#include <vector>
#include <string>

#include "fit/fit.hpp"
#include "io/error.hpp"
#include "sim/sim.hpp"

namespace {

sc::sim::SimResult simulate(std::uint64_t seed, const sc::sim::Plan &plan, double rate_hz = 100,
                            bool white_only = false) {
  sc::sim::Config cfg;
  if (white_only)
    for (int i = 0; i < 3; ++i) {
      cfg.noise.acc.bias_instability[i] = cfg.noise.acc.bias_random_walk[i] = 0;
      cfg.noise.gyr.bias_instability[i] = cfg.noise.gyr.bias_random_walk[i] = 0;
    }
  cfg.rate_hz = rate_hz;
  cfg.seed = seed;
  cfg.lat_deg = std::getenv("SC_LAT") ? std::atof(std::getenv("SC_LAT")) : 45.0;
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
  o.t_ref_degc = r.truth.t_ref_degc;  // coefficients compare only about the same reference
  return o;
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
    const double t = e.id.in(sim.truth);
    std::printf("%-22s %14.7g +- %10.3g  truth %14.7g  z %6.2f\n", e.name.c_str(), e.value, e.sigma,
                t, (e.value - t) / e.sigma);
  }
  EXPECT_LT(std::sqrt(ga / n) * 20, std::sqrt(gb / n));
  EXPECT_LT(std::sqrt(da / nm) * 5, std::sqrt(db / nm));
}

}  // namespace

namespace {

void report(const sc::fit::FitResult &fr, const sc_params_t &truth, bool print_all) {
  for (const auto &st : fr.stages)
    std::printf("stage %s: n %zu p %zu chi2/dof %.3f cond %.3g  %s\n", st.name.c_str(),
                st.n_residuals, st.n_params, st.chi2_dof, st.condition, st.optimiser.c_str());
  for (const auto &w : fr.warnings) std::printf("warning: %s\n", w.c_str());
  for (const auto &e : fr.entries) {
    if (!e.fitted) continue;
    const double t = e.id.in(truth);
    if (print_all || std::abs((e.value - t) / e.sigma) > 3)
      std::printf("%-22s %14.7g +- %10.3g  truth %14.7g  z %6.2f\n", e.name.c_str(), e.value,
                  e.sigma, t, (e.value - t) / e.sigma);
  }
}

// A shorter thermal session (4 plateaus, 5 degC/min ramps): temperature terms are fitted, the
// residuals drop like on the default plan, and no fitted term is off by more than 5 sigma.
TEST(Fit, ThermalSession) {
  const auto sim = simulate(2, sc::sim::thermal_plan({-10, 15, 40, 65}, 5.0, 20.0));
  const auto fr = sc::fit::fit_session(sim.session, options_for(sim));
  report(fr, sim.truth, false);
  std::printf("orders acc %d/%d gyr %d/%d\n", fr.acc_bias_order, fr.acc_scale_order,
              fr.gyr_bias_order, fr.gyr_scale_order);
  EXPECT_GE(fr.acc_bias_order, 1);
  EXPECT_GE(fr.gyr_bias_order, 1);
  double gb = 0, ga = 0, db = 0, da = 0;
  for (const auto &p : fr.poses) {
    gb += p.g_err_before_mps2 * p.g_err_before_mps2;
    ga += p.g_err_after_mps2 * p.g_err_after_mps2;
  }
  for (const auto &m : fr.motions) {
    db += m.dir_err_before_deg * m.dir_err_before_deg;
    da += m.dir_err_after_deg * m.dir_err_after_deg;
  }
  EXPECT_LT(std::sqrt(ga) * 20, std::sqrt(gb));
  EXPECT_LT(std::sqrt(da) * 5, std::sqrt(db));
  for (const auto &e : fr.entries)
    if (e.fitted) {
      EXPECT_GT(e.sigma, 0) << e.name;
      EXPECT_LT(std::abs((e.value - e.id.in(sim.truth)) / e.sigma), 5.0) << e.name;
    }
  EXPECT_DOUBLE_EQ(fr.params.t_min_degc, std::floor(fr.session_t_min_degc * 100) / 100);
  EXPECT_DOUBLE_EQ(fr.params.t_max_degc, std::ceil(fr.session_t_max_degc * 100) / 100);
}

// The biases the report draws as measured points (one per 1 degC bin of the rests) lie on the
// true temperature curve: the accelerometer one at every plateau, within the bias instability's
// few mm/s^2; the gyro one within what the fit allows a rest's rate after calibration (the Earth
// rate plus 3 sigma of a rest's noise), far below the biases themselves.
TEST(Fit, ThermalSessionMeasuredBiasPoints) {
  const auto sim = simulate(2, sc::sim::thermal_plan({-10, 15, 40, 65}, 5.0, 20.0));
  const auto fr = sc::fit::fit_session(sim.session, options_for(sim));
  auto truth_bias = [&](const sc_triad_params_t &t, int i, double T) {
    const double d = T - sim.truth.t_ref_degc;
    return t.bias[i][0] + d * (t.bias[i][1] + d * (t.bias[i][2] + d * t.bias[i][3]));
  };
  std::vector<double> plateaus_seen;
  double acc_max = 0, gyr_max = 0;
  for (const auto &p : fr.acc_bias_points) {
    for (double T : {-10.0, 15.0, 40.0, 65.0})
      if (std::abs(p.temp_degc - T) < 1.5 &&
          std::find(plateaus_seen.begin(), plateaus_seen.end(), T) == plateaus_seen.end())
        plateaus_seen.push_back(T);
    for (int i = 0; i < 3; ++i)
      acc_max = std::max(acc_max, std::abs(p.value[i] - truth_bias(sim.truth.acc, i, p.temp_degc)));
  }
  for (const auto &p : fr.gyr_bias_points)
    for (int i = 0; i < 3; ++i)
      gyr_max = std::max(gyr_max, std::abs(p.value[i] - truth_bias(sim.truth.gyr, i, p.temp_degc)));
  std::printf("acc points %zu (max error %.3g m/s^2), gyr points %zu (max error %.3g rad/s)\n",
              fr.acc_bias_points.size(), acc_max, fr.gyr_bias_points.size(), gyr_max);
  EXPECT_EQ(plateaus_seen.size(), 4u);
  EXPECT_LT(acc_max, 5e-3);
  EXPECT_GE(fr.gyr_bias_points.size(), fr.acc_bias_points.size());
  EXPECT_LT(gyr_max, fr.rest_rate_allowance_rad_s);
}

}  // namespace

namespace {

struct GroupStats {
  double sum = 0, sum2 = 0, max_abs = 0;
  int n = 0;
};

std::map<std::string, GroupStats> recovery(const sc::sim::Plan &base, int seeds, double rate_hz,
                                           std::uint64_t seed0, bool white_only = false) {
  std::map<std::string, GroupStats> g;
  for (int k = 0; k < seeds; ++k) {
    const std::uint64_t seed = seed0 + static_cast<std::uint64_t>(k);
    sc::sim::Plan plan = base;
    plan.initial_rpy_deg[2] = std::fmod(137.5 * static_cast<double>(seed), 360.0);
    const auto sim = simulate(seed, plan, rate_hz, white_only);
    const auto fr = sc::fit::fit_session(sim.session, options_for(sim));
    for (const auto &e : fr.entries) {
      if (!e.fitted) continue;
      const double z = (e.value - e.id.in(sim.truth)) / e.sigma;
      auto &s = g[e.id.group()];
      s.sum += z;
      s.sum2 += z * z;
      s.max_abs = std::max(s.max_abs, std::abs(z));
      ++s.n;
    }
  }
  for (const auto &[name, s] : g)
    std::printf("%-20s n %4d  mean z %6.3f  rms z %6.3f\n", name.c_str(), s.n, s.sum / s.n,
                std::sqrt(s.sum2 / s.n));
  return g;
}

void expect_honest(const std::map<std::string, GroupStats> &g, int units) {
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

// Only white noise (no bias instability or random walk): the normalised errors must be
// standard normal per group -- checks the weights, Earth-rate handling and the covariance.
TEST(Fit, RecoveryWhiteNoise) {
  expect_honest(recovery(sc::sim::default_plan(), 40, 100.0, 100, true), 40);
}

// The realistic MEMS noise of the simulator (white + bias instability + random walk).
TEST(Fit, RecoveryDefaultPlanUncertaintiesHonest) {
  expect_honest(recovery(sc::sim::default_plan(), 40, 100.0, 100), 40);
}

}  // namespace
// ---- sessions that cannot determine the model: one clear error naming what is missing ----

namespace {

sc::sim::Plan plan_of(const std::vector<std::array<double, 3>> &ups, double first_rest_s = 50) {
  sc::sim::Plan p;
  p.name = "test";
  if (first_rest_s > 0) {
    sc::sim::Segment r;
    r.kind = sc::sim::Segment::Kind::Rest;
    r.duration_s = first_rest_s;
    p.segments.push_back(r);
  }
  for (const auto &u : ups) {
    sc::sim::Segment f;
    f.kind = sc::sim::Segment::Kind::FaceUp;
    f.duration_s = 1.5;
    for (int i = 0; i < 3; ++i) f.up[i] = u[static_cast<std::size_t>(i)];
    p.segments.push_back(f);
    sc::sim::Segment r;
    r.kind = sc::sim::Segment::Kind::Rest;
    r.duration_s = 3.0;
    p.segments.push_back(r);
  }
  return p;
}

// The error of a fit that must fail: its code, and its message (which names what the session
// is missing; the code says that it is missing something).
struct FitError {
  sc::ErrorCode code = sc::ErrorCode::Internal;
  std::string what;
};
FitError fit_error(const sc::sim::SimResult &sim) {
  try {
    sc::fit::fit_session(sim.session, options_for(sim));
  } catch (const sc::Error &e) {
    return {e.code(), e.what()};
  }
  ADD_FAILURE() << "the fit succeeded";
  return {};
}

TEST(FitErrors, TooFewPoses) {
  const auto sim = simulate(7, plan_of({{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}}));
  const FitError e = fit_error(sim);
  EXPECT_EQ(e.code, sc::ErrorCode::NotObservable) << e.what;
  EXPECT_NE(e.what.find("too few poses"), std::string::npos) << e.what;
}

TEST(FitErrors, PosesNotDiverse) {
  // Twelve gravity directions, all in the body y-z plane: x never sees gravity.
  std::vector<std::array<double, 3>> ups;
  for (int k = 0; k < 12; ++k) {
    const double a = (k + 1) * 2 * M_PI / 13;
    ups.push_back({0, std::sin(a), std::cos(a)});
  }
  const auto sim = simulate(8, plan_of(ups));
  const FitError e = fit_error(sim);
  EXPECT_EQ(e.code, sc::ErrorCode::NotObservable) << e.what;
  EXPECT_NE(e.what.find("poses not diverse"), std::string::npos) << e.what;
}

// Without an initial rest the session is still fitted (the gyro bias comes from all the
// rests, the noise from the quietest windows), and the result says so.
TEST(FitErrors, NoInitialRestFitsFromThePoses) {
  auto plan = sc::sim::default_plan();
  plan.segments.erase(plan.segments.begin());  // drop the 50 s rest: starts with a rotation
  const auto sim = simulate(9, plan);
  const auto fr = sc::fit::fit_session(sim.session, options_for(sim));
  EXPECT_FALSE(fr.has_initial_rest);
  EXPECT_EQ(fr.noise_from, "quietest windows");
  double ga = 0;
  for (const auto &p : fr.poses) ga += p.g_err_after_mps2 * p.g_err_after_mps2;
  EXPECT_LT(std::sqrt(ga / static_cast<double>(fr.poses.size())), 0.005);
}

TEST(FitErrors, RotationsBeyondRateRange) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = 10;
  cfg.sensor.gyr_range_dps = 20;  // the default plan turns at up to ~100 deg/s
  const auto sim =
      sc::sim::simulate(sc::sim::random_unit(10, cfg.sensor), sc::sim::default_plan(), cfg);
  ASSERT_GT(sim.saturated_samples, 0u);
  const FitError e = fit_error(sim);
  EXPECT_EQ(e.code, sc::ErrorCode::NotObservable) << e.what;
  EXPECT_NE(e.what.find("saturation"), std::string::npos) << e.what;
}

TEST(FitErrors, EmptyAndTinySessions) {
  sc::Session s;
  s.source = "empty.csv";
  sc::fit::FitOptions o;
  EXPECT_THROW(sc::fit::fit_session(s, o), sc::Error);
  for (int i = 0; i < 50; ++i) {
    sc::Sample x;
    x.t_s = 0.01 * i;
    x.acc[2] = 2048;
    s.samples.push_back(x);
  }
  EXPECT_THROW(sc::fit::fit_session(s, o), sc::Error);
}

TEST(FitErrors, TempOrderWithoutTemperatureSpan) {
  const auto sim = simulate(11, sc::sim::default_plan());
  auto o = options_for(sim);
  o.temp_order = 2;
  try {
    sc::fit::fit_session(sim.session, o);
    ADD_FAILURE() << "no error";
  } catch (const sc::Error &e) {
    EXPECT_EQ(e.code(), sc::ErrorCode::NotObservable) << e.what();
  }
}

}  // namespace
