// The accelerometer's second-order nonlinearity K2 and the gyro's quadratic g-sensitivity G2:
// the simulator inverts them exactly, the scalar fit recovers K2 with honest sigmas (other
// seeds than bench_k2), holds it at 0 with a named warning where the poses cannot see it, and
// names G2 as held.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fit/evaluate.hpp"
#include "fit_k2_cases.hpp"
#include "sc/params.h"

namespace {

bool has_warning(const sc::fit::FitResult &r, const std::string &what) {
  for (const auto &w : r.warnings)
    if (w.find(what) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(SimK2, CountsFollowTheExactInverseOfTheCompensation) {
  sc_params_t truth = sc::sim::random_unit(7);
  sc::sim::NonlinearTruth nt;
  nt.acc_k2_mg_per_g2 = 0.8;
  nt.gyr_g2_dph_per_g2 = 30;
  sc::sim::add_nonlinear_truth(truth, 7, nt);
  ASSERT_NE(truth.g_sens2_rad_s_per_mps2sq[1][3], 0.0);
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  cfg.record_truth = true;
  const auto r = sc::sim::simulate(truth, sc::sim::default_plan(), cfg);
  double worst_a = 0, worst_w = 0;
  for (std::size_t k = 0; k < r.session.samples.size(); k += 37) {
    const auto &x = r.session.samples[k];
    const auto &t = r.truth_samples[k];
    double a[3], w[3];
    sc_ref_compensate(&truth, x.acc, x.gyr, x.temp_degc, a, w);
    for (int i = 0; i < 3; ++i) {
      worst_a = std::max(worst_a, std::fabs(a[i] - t.f_body_mps2[i]));
      worst_w = std::max(worst_w, std::fabs(w[i] - t.w_body_rad_s[i]));
    }
  }
  EXPECT_LT(worst_a, 1e-9);
  EXPECT_LT(worst_w, 1e-12);
  // Without the inverse (K2 ignored) the error would be ~K2 g^2 = 0.8 mg at a face.
  sc_params_t lin = truth;
  for (int i = 0; i < 3; ++i) lin.acc_k2_s2_per_m[i] = 0;
  const auto &x = r.session.samples[0];
  double a0[3], a1[3], w0[3];
  sc_ref_compensate(&truth, x.acc, x.gyr, x.temp_degc, a0, w0);
  sc_ref_compensate(&lin, x.acc, x.gyr, x.temp_degc, a1, w0);
  EXPECT_GT((std::fabs(a1[0] - a0[0]) + std::fabs(a1[1] - a0[1]) + std::fabs(a1[2] - a0[2])), 1e-3);
}

TEST(SimK2, DrawIsInTheTypicalRangeAndLeavesTheRestOfTheUnit) {
  const sc_params_t base = sc::sim::random_unit(11);
  sc_params_t p = base;
  sc::sim::add_nonlinear_truth(p, 11, {});
  for (int i = 0; i < 3; ++i) {
    const double mg = std::fabs(p.acc_k2_s2_per_m[i]) * SC_STANDARD_GRAVITY_MPS2 * 1e3;
    EXPECT_GE(mg, 0.1);
    EXPECT_LE(mg, 1.0);
    EXPECT_EQ(p.acc.bias[i][0], base.acc.bias[i][0]);
    for (int k = 0; k < SC_GSENS2_TERMS; ++k) EXPECT_EQ(p.g_sens2_rad_s_per_mps2sq[i][k], 0.0);
  }
}

TEST(FitK2, RecoveredWithHonestSigmas) {
  double z2 = 0;
  int n = 0, held = 0;
  for (std::uint64_t seed = 61; seed <= 72; ++seed) {
    const auto c = sc::test::k2_case(seed);
    const auto z = sc::test::k2_z(c);
    // K2 goes in only where it improves the held-out prediction: a small K2 may be held, and
    // says so.
    if (z.empty()) {
      ++held;
      EXPECT_TRUE(has_warning(c.fit, "does not improve the held-out prediction")) << seed;
      continue;
    }
    ASSERT_EQ(z.size(), 3u) << "seed " << seed;
    for (double v : z) {
      EXPECT_LT(std::fabs(v), 4.5) << "seed " << seed;
      z2 += v * v;
      ++n;
    }
    // The sigma is small against the typical K2 (it is observable here).
    for (const auto &e : c.fit.entries)
      if (e.id.kind == sc::fit::ParamId::Kind::AccK2) {
        EXPECT_LT(e.sigma, 0.2e-3 / SC_STANDARD_GRAVITY_MPS2) << e.name;
        EXPECT_EQ(e.unit, "1/(m/s^2)");
      }
  }
  EXPECT_LE(held, 3) << "K2 (0.1..1 mg/g^2) held on most units of the default plan";
  const double zr = std::sqrt(z2 / n);
  EXPECT_GT(zr, 0.6);
  EXPECT_LT(zr, 1.45);
}

TEST(FitK2, InTheAccelerometerCovarianceBlock) {
  const auto c = sc::test::k2_case(75);
  bool found = false;
  for (const auto &b : c.fit.covariance)
    for (const auto &nm : b.names)
      if (nm == "acc.k2.z") {
        found = true;
        EXPECT_EQ(b.kind, sc::fit::FitStage::Acc) << b.stage;
      }
  EXPECT_TRUE(found);
  EXPECT_TRUE(has_warning(c.fit, "quadratic g-sensitivity G2"));
}

TEST(FitK2, ZeroTruthIsLeftOutUnlessItPays) {
  // A unit without K2: K2 is observable on the default plan but is installed only when it
  // improves the held-out prediction (docs/fit.md, "Terms only where they pay"); when held, the
  // warning gives both scores, and an installed K2 is zero within its sigma.
  sc::sim::NonlinearTruth nt;
  nt.acc_k2_mg_per_g2 = 0;
  for (std::uint64_t seed : {77u, 78u}) {
    const auto c = sc::test::k2_case(seed, nt);
    const auto z = sc::test::k2_z(c);
    if (z.empty())
      EXPECT_TRUE(has_warning(c.fit, "does not improve the held-out prediction")) << seed;
    else
      EXPECT_EQ(z.size(), 3u) << seed;
    for (double v : z) EXPECT_LT(std::fabs(v), 4.5) << seed;
  }
}

TEST(FitK2, HeldWithAWarningWhenThePosesAreOnlyTheSixFaces) {
  sc::sim::FacesOptions fo;
  fo.seed = 5;
  // The six faces as plain rests of the scalar method (no corners, no edges).
  sc::sim::Plan plan = sc::sim::faces_plan(fo);
  const auto truth_seed = 78u;
  sc_params_t truth = sc::sim::random_unit(truth_seed);
  sc::sim::add_nonlinear_truth(truth, truth_seed, {});
  sc::sim::Config cfg;
  cfg.seed = 2000;
  const auto sim = sc::sim::simulate(truth, plan, cfg);
  auto o = sc::test::k2_fit_options(sim, cfg.lat_deg);
  o.method = sc::fit::FitMethod::Auto;
  const auto r = sc::fit::fit_session(sim.session, o);
  for (const auto &e : r.entries)
    if (e.id.kind == sc::fit::ParamId::Kind::AccK2) {
      EXPECT_FALSE(e.fitted) << e.name;
      EXPECT_EQ(e.value, 0.0);
    }
  EXPECT_TRUE(has_warning(r, "K2")) << "no warning names K2";
}

TEST(FitK2, CheckOnASecondSessionShowsWhatK2IsWorth) {
  // K2 of 1 mg/g^2 on every axis; the calibration with and without its K2 on a second session
  // of the same unit (another noise seed), as `strapcal check` reports it.
  sc::sim::NonlinearTruth nt;
  nt.acc_k2_mg_per_g2 = 1.0;
  const auto c = sc::test::k2_case(79, nt);
  sc::sim::Config cfg2;
  cfg2.seed = 5079;
  const auto second = sc::sim::simulate(c.sim.truth, sc::sim::default_plan(), cfg2);
  sc::fit::DetectOptions d;
  d.require_initial_rest = false;
  const auto det = sc::fit::detect_static(second.session, d);
  const sc_params_t with = sc::fit::params_for_session(c.fit.params, second.session);
  sc_params_t without = with;
  for (int i = 0; i < 3; ++i) without.acc_k2_s2_per_m[i] = 0;
  const auto ew = sc::fit::evaluate(second.session, det, with, second.g_mps2);
  const auto eo = sc::fit::evaluate(second.session, det, without, second.g_mps2);
  EXPECT_LT(ew.g_rms_mps2, 0.5 * eo.g_rms_mps2)
      << "with K2 " << ew.g_rms_mps2 << " without " << eo.g_rms_mps2;
}
