// Thermal ramps (fit/thermal.hpp): seeded simulator cases against the truth, each effect the
// simulator adds (sim/thermal_effects.hpp), the refusals, and the real 70-minute ramp.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fit/thermal.hpp"
#include "io/error.hpp"
#include "importers/import.hpp"
#include "sim/sim.hpp"

namespace {

using sc::fit::ThermalFit;
using sc::fit::ThermalOptions;

struct Ramp {
  sc::sim::SimResult sim;
  double f_b[3], w_b[3];  // the true specific force and rate in the ramp's orientation
};

Ramp simulate_ramp(std::uint64_t seed, const std::string &kind, const sc::sim::Config &base,
                   double rate_hz = 10.0) {
  sc::sim::RampOptions ro;
  ro.kind = kind;
  ro.seed = seed;
  sc::sim::Config cfg = base;
  cfg.seed = seed;
  cfg.rate_hz = rate_hz;
  cfg.record_truth = true;
  Ramp r;
  r.sim = sc::sim::simulate(sc::sim::random_unit(seed), sc::sim::ramp_plan(ro), cfg);
  for (int i = 0; i < 3; ++i) {
    r.f_b[i] = r.sim.truth_samples[0].f_body_mps2[i];
    r.w_b[i] = r.sim.truth_samples[0].w_body_rad_s[i];
  }
  r.sim.truth_samples.clear();
  return r;
}

// The raw reading (counts) of a noise-free sensor in the ramp's orientation at T, by the model
// of sc/params.h inverted (as the simulator does), without the effects beyond it.
double truth_raw(const Ramp &r, int c, double T) {
  const sc_params_t &p = r.sim.truth;
  const double dT = T - p.t_ref_degc;
  const bool acc = c < 3;
  const auto &tri = acc ? p.acc : p.gyr;
  Eigen::Matrix3d M;
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) M(i, j) = tri.m[i][j];
    const double x = acc ? r.f_b[i] : r.w_b[i];
    v[i] = x / (1.0 + tri.scale_tc[i][0] * dT + tri.scale_tc[i][1] * dT * dT);
  }
  const Eigen::Vector3d u = M.inverse() * v;
  const int i = c % 3;
  const double *b = tri.bias[i];
  double g = 0;
  if (!acc)
    for (int j = 0; j < 3; ++j) g += p.g_sens_rad_s_per_mps2[i][j] * r.f_b[j];
  return (u[i] + b[0] + dT * (b[1] + dT * (b[2] + dT * b[3])) + g) / tri.lsb_weight;
}

ThermalFit fit_one(const Ramp &r, ThermalOptions o = ThermalOptions{}) {
  return sc::fit::fit_thermal({&r.sim.session}, o);
}

// The fitted change of axes [c_first, 6) within 4.5 sigma of the truth's at -10, 30, 60 degC.
void expect_curve_near_truth(const ThermalFit &f, const Ramp &r, int c_first = 0) {
  for (int c = c_first; c < 6; ++c) {
    const auto &ax = f.axis[c];
    for (double T : {-10.0, 30.0, 60.0}) {
      const double truth = truth_raw(r, c, T) - truth_raw(r, c, f.t_ref_degc);
      EXPECT_LT(std::abs(ax.change(T, f.t_ref_degc) - truth),
                4.5 * ax.change_sigma(T, f.t_ref_degc))
          << ax.name << " at " << T;
    }
  }
}

double rms(const std::vector<double> &z) {
  double s = 0;
  for (double v : z) s += v * v;
  return std::sqrt(s / static_cast<double>(z.size()));
}

constexpr int kSeeds = 16;

}  // namespace

// The cubic case: the fitted change of every axis against the truth's, at three temperatures,
// in units of its sigma; the held-out residual within 1.5 of the noise floor; no lag, no leg
// difference claimed.
TEST(Thermal, CubicCurveHonestAcrossSeeds) {
  std::vector<double> z, ratio;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Ramp r = simulate_ramp(static_cast<std::uint64_t>(seed), "cycle", sc::sim::Config{});
    const ThermalFit f = fit_one(r);
    EXPECT_FALSE(f.temp.lag_applied)
        << "seed " << seed << " lag " << f.temp.lag_s << " +- " << f.temp.lag_sigma_s << " gain "
        << f.temp.lag_heldout_gain << " lr " << f.temp.lag_log_lr;
    for (int c = 0; c < 6; ++c) {
      const auto &ax = f.axis[c];
      EXPECT_EQ(ax.order, 3) << ax.name;
      ratio.push_back(ax.heldout_rms[3] / ax.heldout_floor[3]);
      EXPECT_LE(ratio.back(), 1.8) << ax.name << " seed " << seed;
      for (double T : {-10.0, 10.0, 60.0}) {
        const double truth = truth_raw(r, c, T) - truth_raw(r, c, f.t_ref_degc);
        z.push_back((ax.change(T, f.t_ref_degc) - truth) / ax.change_sigma(T, f.t_ref_degc));
      }
      if (ax.legs_compared) {
        // No hysteresis in the truth: the difference is noise.
        EXPECT_LT(std::abs(ax.leg_diff), 4.0 * ax.leg_diff_sigma) << ax.name << " seed " << seed;
      }
    }
  }
  const double zr = rms(z);
  double rmean = 0;
  for (double v : ratio) rmean += v / static_cast<double>(ratio.size());
  std::printf("cubic: curve error / sigma rms %.3f over %zu values; held-out / floor mean %.3f\n",
              zr, z.size(), rmean);
  EXPECT_LE(rmean, 1.5);
  EXPECT_GT(zr, 0.7);
  EXPECT_LT(zr, 1.4);
}

// Hysteresis: +h/2 heating, -h/2 cooling. The leg difference against h, in its sigma.
TEST(Thermal, HysteresisDifferenceHonestAcrossSeeds) {
  sc::sim::Config cfg;
  const double h_acc = 0.01, h_gyr = 150.0 * M_PI / 180.0 / 3600.0;
  for (int i = 0; i < 3; ++i) {
    cfg.thermal.acc_hysteresis_mps2[i] = h_acc * (i == 1 ? -1 : 1);
    cfg.thermal.gyr_hysteresis_rad_s[i] = h_gyr * (i == 1 ? -1 : 1);
  }
  std::vector<double> z;
  int warned = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Ramp r = simulate_ramp(static_cast<std::uint64_t>(seed) + 100, "cycle", cfg);
    ThermalOptions o;
    o.lag = 0;  // a lag and a hysteresis both make the legs differ; this case has no lag
    const ThermalFit f = fit_one(r, o);
    for (int c = 0; c < 6; ++c) {
      const auto &ax = f.axis[c];
      ASSERT_TRUE(ax.legs_compared) << ax.name;
      const double h = (c < 3 ? cfg.thermal.acc_hysteresis_mps2[c % 3]
                              : cfg.thermal.gyr_hysteresis_rad_s[c % 3]) /
                       (c < 3 ? r.sim.truth.acc.lsb_weight : r.sim.truth.gyr.lsb_weight);
      z.push_back((ax.leg_diff - h) / ax.leg_diff_sigma);
      warned += std::abs(ax.leg_diff) > 3.0 * ax.leg_diff_sigma;
    }
  }
  const double zr = rms(z);
  std::printf("hysteresis: leg difference error / sigma rms %.3f over %zu, %d of %zu warned\n", zr,
              z.size(), warned, z.size());
  EXPECT_GT(zr, 0.7);
  EXPECT_LT(zr, 1.4);
  EXPECT_GE(warned, static_cast<int>(z.size()) * 9 / 10);  // h is 5-30 sigma: found
}

// A fifth-order true bias: the cubic is chosen (the firmware's highest) and its held-out
// residual is reported well above the noise floor, with a warning.
TEST(Thermal, QuinticBiasReportedNotHidden) {
  sc::sim::Config cfg;
  for (int i = 0; i < 3; ++i) cfg.thermal.acc_bias_t5[i] = 3e-10;  // 0.06 m/s^2 at 45 degC
  const Ramp r = simulate_ramp(7, "heating", cfg);
  const ThermalFit f = fit_one(r);
  EXPECT_EQ(f.acc_order, 3);
  for (int c = 0; c < 3; ++c)
    EXPECT_GT(f.axis[c].heldout_rms[3] / f.axis[c].heldout_floor[3], 1.5) << f.axis[c].name;
}

// 1 degC steps; a reading updated every 1.28 s; both at 0.125 degC: detected, printed, and
// reconstructed, so that each predicts held-out temperatures nearly as well (within 25 %) as the
// same ramp read finely every sample (same seed: same unit, same noise).
TEST(Thermal, CoarseAndSlowTemperatureReadings) {
  auto heldout = [](const ThermalFit &f, int c) { return f.axis[c].heldout_rms[3]; };
  struct Case {
    double lsb, update_s;
    std::uint64_t seed;
  };
  for (const Case k : {Case{1.0, 0, 3}, Case{1.0 / 256.0, 1.28, 4}, Case{0.125, 1.28, 6}}) {
    sc::sim::Config fine_cfg, cfg;
    cfg.sensor.temp_lsb_degc = k.lsb;
    cfg.thermal.temp_update_s = k.update_s;
    const ThermalFit fine = fit_one(simulate_ramp(k.seed, "heating", fine_cfg));
    const ThermalFit f = fit_one(simulate_ramp(k.seed, "heating", cfg));
    SCOPED_TRACE("lsb " + std::to_string(k.lsb) + " update " + std::to_string(k.update_s));
    EXPECT_FALSE(fine.temp.reconstructed);
    EXPECT_TRUE(f.temp.reconstructed);
    EXPECT_EQ(f.temp.quantised, k.lsb >= 0.1);
    EXPECT_NEAR(f.temp.resolution_degc, k.lsb, 1e-9);
    if (k.lsb < 0.1) {
      // Fine steps: the reading changes at every update, the interval is seen.
      EXPECT_TRUE(f.temp.held);
      EXPECT_NEAR(f.temp.update_s, k.update_s, 0.11);  // one sample at 10 Hz
    }
    for (int c = 0; c < 6; ++c) EXPECT_LE(heldout(f, c), 1.25 * heldout(fine, c)) << f.axis[c].name;
  }
}

// A bias lagging the reading by 60 s on a heating and cooling cycle: found, applied.
TEST(Thermal, LagEstimatedAndApplied) {
  sc::sim::Config cfg;
  cfg.thermal.bias_lag_s = 60.0;
  const Ramp r = simulate_ramp(5, "cycle", cfg);
  const ThermalFit f = fit_one(r);
  EXPECT_TRUE(f.temp.lag_applied);
  EXPECT_NEAR(f.temp.lag_s, 60.0, 6.0);
  for (int c = 0; c < 6; ++c)
    EXPECT_LE(f.axis[c].heldout_rms[3] / f.axis[c].heldout_floor[3], 1.5) << f.axis[c].name;
}

// An uneven ramp (slow and fast stretches): every temperature bin weighs the same, so the
// effective sample count is well below the sample count; the curve stays within its sigmas.
TEST(Thermal, UnevenRampWeightedByTemperature) {
  const Ramp r = simulate_ramp(9, "uneven", sc::sim::Config{});
  const ThermalFit f = fit_one(r);
  EXPECT_LT(f.effective_samples, 0.8 * static_cast<double>(r.sim.session.samples.size()));
  expect_curve_near_truth(f, r);
}

// A freezer soak then a warm-up that slows down: one heating leg, the curve within its sigmas.
TEST(Thermal, FreezerSoakWarmUp) {
  const Ramp r = simulate_ramp(13, "soak", sc::sim::Config{});
  const ThermalFit f = fit_one(r);
  for (const auto &l : f.leg_list) EXPECT_TRUE(l.heating);
  expect_curve_near_truth(f, r);
}

// Two ramps of one unit in two orientations (a heating run and a cooling run): one curve, a
// constant per ramp. The gyro's curve is the same in any orientation (its scale terms act on
// the Earth rate only), so it matches the truth within its sigmas; each ramp's orientation is
// its own.
TEST(Thermal, TwoRampsOneCurve) {
  const sc_params_t unit = sc::sim::random_unit(31);
  Ramp a, b;
  for (int k = 0; k < 2; ++k) {
    sc::sim::RampOptions ro;
    ro.kind = k == 0 ? "heating" : "cooling";
    ro.seed = 40 + k;
    sc::sim::Config cfg;
    cfg.seed = 50 + k;
    cfg.rate_hz = 10;
    cfg.record_truth = true;
    Ramp &r = k == 0 ? a : b;
    r.sim = sc::sim::simulate(unit, sc::sim::ramp_plan(ro), cfg);
    for (int i = 0; i < 3; ++i) {
      r.f_b[i] = r.sim.truth_samples[0].f_body_mps2[i];
      r.w_b[i] = r.sim.truth_samples[0].w_body_rad_s[i];
    }
    r.sim.truth_samples.clear();
  }
  const ThermalFit f = sc::fit::fit_thermal({&a.sim.session, &b.sim.session}, ThermalOptions{});
  ASSERT_EQ(f.ramps.size(), 2u);
  const double cosang = f.ramps[0].gravity_dir[0] * f.ramps[1].gravity_dir[0] +
                        f.ramps[0].gravity_dir[1] * f.ramps[1].gravity_dir[1] +
                        f.ramps[0].gravity_dir[2] * f.ramps[1].gravity_dir[2];
  EXPECT_LT(cosang, std::cos(5.0 * M_PI / 180.0));  // two orientations
  for (int c = 3; c < 6; ++c) ASSERT_EQ(f.axis[c].ramp_const.size(), 2u);
  expect_curve_near_truth(f, a, 3);
}

// A session with poses is not a ramp; a ramp that barely warms is refused; both name the file.
TEST(Thermal, RefusesWhatIsNotARamp) {
  sc::sim::Config cfg;
  cfg.rate_hz = 50;
  sc::sim::SimResult s = sc::sim::simulate(sc::sim::random_unit(1), sc::sim::default_plan(), cfg);
  s.session.source = "poses.csv";
  try {
    sc::fit::fit_thermal({&s.session}, ThermalOptions{});
    FAIL() << "a multi-position session was taken as a ramp";
  } catch (const sc::Error &e) {
    EXPECT_EQ(e.code(), sc::ErrorCode::NotObservable);
    EXPECT_NE(std::string(e.what()).find("poses.csv"), std::string::npos) << e.what();
  }
  // default plan: constant 25 degC
  sc::Session flat = s.session;
  for (auto &x : flat.samples) x.temp_degc = 25.0 + 0.001 * x.t_s;
  try {
    sc::fit::fit_thermal({&flat}, ThermalOptions{});
    FAIL() << "a ramp of 0.2 degC was fitted";
  } catch (const sc::Error &e) {
    EXPECT_EQ(e.code(), sc::ErrorCode::NotObservable);
  }
}

// The real 70-minute ramp (tests/data/real/tofupilot_thermal): the figures docs/fit.md quotes.
TEST(Thermal, RealRampFiguresReproduce) {
  sc::ImportOptions io;
  io.columns = {"t_us",       "gyr_x_rad_s", "gyr_y_rad_s", "gyr_z_rad_s", "acc_x_mps2",
                "acc_y_mps2", "acc_z_mps2",  "-",           "temp_degc"};
  const sc::Session s = sc::import_session_file(
      std::string(SC_TEST_DATA_DIR) + "/real/tofupilot_thermal/imu_raw_data.csv", io);
  const ThermalFit f = sc::fit::fit_thermal({&s}, ThermalOptions{});
  int heat = 0, cool = 0;
  for (const auto &l : f.leg_list) (l.heating ? heat : cool)++;
  EXPECT_EQ(heat, 2);
  EXPECT_EQ(cool, 2);
  EXPECT_EQ(f.acc_order, 3);
  EXPECT_EQ(f.gyr_order, 3);
  // A lag of some tens of seconds lowers the held-out error, but the likelihood under the
  // noise model does not prefer it: on this unit the legs' difference is a hysteresis as much
  // as a lag, and no lag is applied (docs/fit.md).
  EXPECT_FALSE(f.temp.lag_applied);
  EXPECT_GT(f.temp.lag_s, 15.0);
  EXPECT_LT(f.temp.lag_s, 60.0);
  EXPECT_LT(f.temp.lag_log_lr, 0.0);
  // gyro y: the dominant drift, about 0.05 rad/s over the range (PROVENANCE.txt), followed by
  // the cubic to the noise floor.
  const auto &gy = f.axis[4];
  EXPECT_NEAR(gy.change(74.0, f.t_ref_degc) - gy.change(-17.6, f.t_ref_degc), 0.051, 0.003);
  EXPECT_LT(gy.heldout_rms[3] / gy.heldout_floor[3], 1.8);
  // acc z (along gravity): 0.43 m/s^2 over the range; legs differ by 0.07 m/s^2 (>3 sigma);
  // the cubic leaves about 3 times the noise floor on held-out temperatures.
  const auto &az = f.axis[2];
  EXPECT_NEAR(az.change(-17.6, f.t_ref_degc) - az.change(74.0, f.t_ref_degc), 0.43, 0.03);
  ASSERT_TRUE(az.legs_compared);
  EXPECT_NEAR(az.leg_diff, 0.074, 0.015);
  EXPECT_GT(std::abs(az.leg_diff), 3.0 * az.leg_diff_sigma);
  EXPECT_GT(az.heldout_rms[3] / az.heldout_floor[3], 2.0);
}
