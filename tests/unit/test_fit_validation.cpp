// The fit on the paths users take, judged on a second session of the same unit (fit_cases.hpp):
// without --lat or with a wrong one (the vertical Earth rate against the isotropic
// g-sensitivity), a warm-up during an ordinary session, forced temperature orders, two and
// three plateaus. Each case asserts the figures of `strapcal check` on the other session.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "fit_cases.hpp"

namespace {

using sc::test::CaseResult;
using sc::test::FitCase;

constexpr double kEarthDph = 15.041;

bool has_warning(const sc::fit::FitResult &r, const std::string &part) {
  for (const auto &w : r.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

void print(const FitCase &c, const CaseResult &r) {
  if (r.refused) {
    std::printf("%-44s refused: %s\n", c.label().c_str(), r.error.c_str());
    return;
  }
  std::printf("%-44s |a|-g %.4g -> %.4g m/s^2, dir %.3g -> %.3g deg, rest %.4g -> %.4g deg/h\n",
              c.label().c_str(), r.before.g_rms_mps2, r.after.g_rms_mps2, r.before.dir_rms_deg,
              r.after.dir_rms_deg, r.before.rest_rms_dph, r.after.rest_rms_dph);
}

CaseResult run(const FitCase &c, bool force = false) {
  CaseResult r = sc::test::run_case(c, force);
  print(c, r);
  return r;
}

// Issue: the default fit without --lat installed a g-sensitivity the data cannot determine;
// the gyro at rest was off by 1171 deg/h on this very case after calibration.
TEST(FitNoLatitude, RegressionDefaultSeed3) {
  FitCase c;
  c.seed = 3;
  const CaseResult lat = run(c);
  c.has_lat = false;
  const CaseResult nolat = run(c);
  ASSERT_FALSE(lat.refused) << lat.error;
  ASSERT_FALSE(nolat.refused) << nolat.error;
  EXPECT_LE(nolat.after.rest_rms_dph, 1.5 * lat.after.rest_rms_dph + kEarthDph);
  EXPECT_LT(nolat.after.rest_rms_dph, 60.0);
  EXPECT_FALSE(nolat.worse());
  // The fit's own summary reports the figure that `check` reports.
  EXPECT_GT(nolat.fit.rest_rate_rms_rad_s, 0.0);
  EXPECT_LT(nolat.fit.rest_rate_rms_rad_s, nolat.fit.rest_rate_allowance_rad_s * 1.5);
}

// Without a latitude and with one wrong by 30 deg: the rest rate after calibration within 1.5x
// of the with-latitude figure plus the Earth rate, and honest sigmas (normalised error rms
// 0.7..1.4 per group) across seeds.
TEST(FitNoLatitude, HonestAcrossSeedsWithoutAndWithWrongLatitude) {
  struct Z {
    double s2 = 0;
    int n = 0;
  };
  for (int mode = 0; mode < 2; ++mode) {
    std::map<std::string, Z> z;
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      FitCase c;
      c.seed = seed;
      const CaseResult lat = run(c);
      if (mode == 0)
        c.has_lat = false;
      else
        c.lat_error_deg = 30;
      const CaseResult r = run(c);
      ASSERT_FALSE(r.refused) << c.label() << ": " << r.error;
      EXPECT_LE(r.after.rest_rms_dph, 1.5 * lat.after.rest_rms_dph + kEarthDph) << c.label();
      EXPECT_FALSE(r.worse()) << c.label();
      for (const auto &e : r.fit.entries) {
        if (!e.fitted) continue;
        const double ze = (e.value - e.id.in(r.truth)) / e.sigma;
        auto &g = z[e.id.group()];
        g.s2 += ze * ze;
        ++g.n;
      }
    }
    for (const auto &[name, g] : z) {
      const double rms = std::sqrt(g.s2 / g.n);
      std::printf("%s %-14s n %3d rms z %.3f\n", mode == 0 ? "no --lat " : "lat +30  ",
                  name.c_str(), g.n, rms);
      EXPECT_GE(rms, 0.7) << name;
      EXPECT_LE(rms, 1.4) << name;
    }
  }
}

// Case 1: a 2.2 degC warm-up during an ordinary session gave cubic terms confounded with the
// orientation (direction error 69 deg on a second session). Now: order 0 with a warning.
TEST(FitTemperatureSupport, WarmUpFitsAtTheMeanTemperature) {
  for (double heat : {2.0, 6.0, 10.0}) {
    FitCase c;
    c.self_heat_degc = heat;
    c.seed = 2;
    const CaseResult r = run(c);
    ASSERT_FALSE(r.refused) << r.error;
    EXPECT_EQ(r.fit.acc_bias_order, 0);
    EXPECT_EQ(r.fit.gyr_bias_order, 0);
    EXPECT_FALSE(r.worse());
    EXPECT_LT(r.after.g_rms_mps2, 0.01);
    EXPECT_LT(r.after.dir_rms_deg, 0.1);
    if (heat >= 6) {
      EXPECT_TRUE(has_warning(r.fit, "temperature terms limited to order 0"));
    }
  }
}

// Case 2: a forced lower order on a thermal session left the drift to the pose floor until the
// objective went flat (c0 = -696 m/s^2). Now the floor comes from the supported model; the order
// the user forced is installed as asked (issue 26: refusing it was a false refusal, the result
// still beats no calibration), with a warning naming the misfit and the sigmas scaled by
// sqrt(chi2/dof).
TEST(FitTemperatureSupport, ForcedOrderContradictedIsInstalledWithTheMisfitNamed) {
  FitCase c;
  c.plan = "thermal";
  c.temp_order = 0;
  c.seed = 1;
  const CaseResult r = run(c);
  ASSERT_FALSE(r.refused) << r.error;
  EXPECT_TRUE(has_warning(r.fit, "--temp-order 0 given"));
  EXPECT_TRUE(has_warning(r.fit, "installed as asked by --temp-order"));
  double chi2_dof = 0;
  for (const auto &st : r.fit.stages)
    if (st.kind == sc::fit::FitStage::Acc) chi2_dof = st.chi2_dof;
  EXPECT_GT(chi2_dof, 30.0);
  EXPECT_TRUE(has_warning(r.fit, "sqrt(chi2/dof) = "));
  EXPECT_LT(r.after.dir_rms_deg, r.before.dir_rms_deg);
  EXPECT_LT(r.after.g_rms_mps2, r.before.g_rms_mps2);
  for (const auto &e : r.fit.entries)
    if (e.name.rfind("acc.bias.", 0) == 0 && e.fitted) {
      EXPECT_LT(std::abs(e.value), 2.0) << e.name;
    }
}

// Case 3: two plateaus support at most a linear term (a quadratic was right at 15 and 35 degC
// and wrong in between). Judged at 25 degC, between them.
TEST(FitTemperatureSupport, TwoPlateausAtMostLinear) {
  FitCase c;
  c.plan = "thermal";
  c.plateaus = {15, 35};
  c.seed = 1;
  const CaseResult r = run(c);
  ASSERT_FALSE(r.refused) << r.error;
  EXPECT_LE(r.fit.acc_bias_order, 1);
  EXPECT_LE(r.fit.gyr_bias_order, 1);
  EXPECT_FALSE(r.worse());
  EXPECT_LT(r.after.g_rms_mps2, 0.01);
}

// Case 4: three plateaus support at most order 2 (BIC chose cubic: 34x the bias error).
TEST(FitTemperatureSupport, ThreePlateausAtMostQuadratic) {
  FitCase c;
  c.plan = "thermal";
  c.plateaus = {0, 25, 50};
  c.seed = 1;
  const CaseResult r = run(c);
  ASSERT_FALSE(r.refused) << r.error;
  EXPECT_LE(r.fit.acc_bias_order, 2);
  EXPECT_FALSE(r.worse());
  EXPECT_LT(r.after.g_rms_mps2, 0.005);
}

// Case 4b: three plateaus over a qualification range (-20, 25, 70 degC). The gyro motion stage
// refused it (chi2/dof 41: the end attitudes of the 1400 s ramp rests were integrated over the
// whole rest, 2-4 deg of drift), and the gyro bias slope took the true cubic with a sigma that
// did not know it (|z| 6-10); both fixed (docs/fit.md "Few temperature plateaus").
TEST(FitTemperatureSupport, ThreePlateausWideRange) {
  FitCase c;
  c.plan = "thermal";
  c.plateaus = {-20, 25, 70};
  c.seed = 1;
  const CaseResult r = run(c);
  ASSERT_FALSE(r.refused) << r.error;
  EXPECT_FALSE(r.worse());
  EXPECT_LT(r.after.dir_rms_deg, 0.05);
  int n = 0;
  for (const auto &e : r.fit.entries)
    if (e.fitted && e.id.group() == "gyr.bias.c1") {
      EXPECT_LT(std::abs((e.value - e.id.in(r.truth)) / e.sigma), 4.0) << e.name;
      ++n;
    }
  EXPECT_EQ(n, 3);
}

// Case 4c: the same plan on a unit with a large cubic bias (seed 7): the order-2 polynomial the
// three plateaus support leaves up to 0.14 m/s^2 at the -20 and 70 degC poses. The motion stage
// did not know its end directions carry that and refused (chi2/dof 1.09e3) a calibration that,
// forced, is better than none on a second session; its sigma now takes the accelerometer's
// pose-level floor at each end's temperature (Engine::acc_pose_floor2).
TEST(FitTemperatureSupport, ThreePlateausLargeCubicBiasNotRefused) {
  FitCase c;
  c.plan = "thermal";
  c.plateaus = {-20, 25, 70};
  c.seed = 7;
  const CaseResult r = run(c);
  ASSERT_FALSE(r.refused) << r.error;
  EXPECT_FALSE(r.worse());
  EXPECT_LT(r.after.dir_rms_deg, 0.5 * r.before.dir_rms_deg);
  double chi2_dof = 0;
  for (const auto &st : r.fit.stages)
    if (st.kind == sc::fit::FitStage::GyrMotion) chi2_dof = st.chi2_dof;
  EXPECT_GT(chi2_dof, 0.1);
  EXPECT_LT(chi2_dof, 3.0);
}

// Case 5: the thermal plan without --lat.
TEST(FitTemperatureSupport, ThermalWithoutLatitude) {
  FitCase c;
  c.plan = "thermal";
  c.seed = 2;
  const CaseResult lat = run(c);
  c.has_lat = false;
  const CaseResult r = run(c);
  ASSERT_FALSE(lat.refused) << lat.error;
  ASSERT_FALSE(r.refused) << r.error;
  EXPECT_LE(r.after.rest_rms_dph, 1.5 * lat.after.rest_rms_dph + kEarthDph);
  EXPECT_FALSE(r.worse());
}

// A session without temperature (imu_tk files) warns that a drift may hide in it.
TEST(FitTemperatureSupport, NoTemperatureWarnsAboutDrift) {
  const sc::sim::Config cfg = sc::test::case_config(4);
  const sc_params_t truth = sc::sim::random_unit(4, cfg.sensor);
  auto sim = sc::sim::simulate(truth, sc::sim::default_plan(), cfg);
  sim.session.has_temp = false;
  sc::fit::FitOptions o;
  o.has_lat = true;
  o.lat_deg = sc::test::kLat;
  o.acc_lsb_mps2 = truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = truth.gyr.lsb_weight;
  const auto r = sc::fit::fit_session(sim.session, o);
  EXPECT_TRUE(has_warning(r, "temperature drift during it cannot be seen"));
}

}  // namespace

// Issue 26: the default plan cut to its first 9 poses was refused by the held-out motion guard
// (8-102 deg "after" against ~2 deg before) while, forced, it gave 0.013-0.018 deg on a second
// session: the rests began inside the turns. Now it fits, and is better than no calibration on a
// second session.
TEST(FitCutSession, FirstNinePosesFitAndBeatUncalibrated) {
  sc::test::FitCase c;
  c.seed = 1003;
  c.cut_poses = 9;
  const auto r = sc::test::run_case(c);
  ASSERT_FALSE(r.refused) << r.error;
  EXPECT_FALSE(r.worse()) << "dir " << r.before.dir_rms_deg << " -> " << r.after.dir_rms_deg;
  EXPECT_LT(r.after.dir_rms_deg, 0.2 * r.before.dir_rms_deg);
}
