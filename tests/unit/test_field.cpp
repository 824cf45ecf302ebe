// strapcal — in-field zero-rate and reversal routines, fed with simulated compensated samples
// (test_field_sim.hpp): honest uncertainty over many seeds, motion and bump rejection, the
// horizontal Earth rate left by a zero-rate and removed by a reversal, rotation checks, commit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "flash_emul.hpp"
#include "sc/field.h"
#include "sc/store.h"
#include "test_field_sim.hpp"

using namespace sc_test;

namespace {
constexpr uint32_t kRate = 100;  // Hz: keeps 200 seeds x 30 s fast (also under ASan)
constexpr double kLat = 45.0 * kDeg;

Eigen::Vector3d bias_of(const sc_field_result_t &r) {
  return {q22(r.bias_rad_s[0]), q22(r.bias_rad_s[1]), q22(r.bias_rad_s[2])};
}
Eigen::Vector3d sigma_of(const sc_field_result_t &r) {
  return {q22(r.sigma_rad_s[0]), q22(r.sigma_rad_s[1]), q22(r.sigma_rad_s[2])};
}

// One zero-rate session; returns the state, the result, and the truth the routine should
// recover: the mean bias over the window plus the horizontal Earth rate (it stays in).
sc_field_state_t zero_rate(uint32_t seed, sc_field_result_t *res, Eigen::Vector3d *truth,
                           Eigen::Vector3d *earth_h = nullptr, uint32_t rate = kRate,
                           uint32_t window_s = 30) {
  ImuSim sim(seed, rate, kLat);
  sc_field_config_t cfg = sim_config(rate, kLat);
  cfg.window_samples = window_s * cfg.block_samples;
  sc_field_t f;
  EXPECT_EQ(sc_field_start_zero_rate(&f, &cfg), SC_OK);
  Eigen::Vector3d bsum = Eigen::Vector3d::Zero();
  uint64_t n = 0;
  sc_field_state_t st = SC_FIELD_MEASURE;
  while (st == SC_FIELD_MEASURE) {
    sc_comp_sample_t s = sim.next();
    bsum += sim.bias_now();
    ++n;
    st = sc_field_feed(&f, &s);
  }
  sc_field_result(&f, res);
  Eigen::Vector3d up = sim.up_body();
  Eigen::Vector3d e = sim.earth_body();
  Eigen::Vector3d eh = e - up * up.dot(e);
  if (earth_h) *earth_h = eh;
  *truth = bsum / double(n) + eh;
  return st;
}
}  // namespace

TEST(Field, DefaultConfigIsValidAndBadOnesAreRefused) {
  sc_field_config_t c;
  sc_field_config_default(&c, 200);
  EXPECT_EQ(sc_field_config_check(&c), SC_OK);
  sc_field_config_t b = c;
  b.window_samples = c.block_samples * 3;  // fewer than 4 blocks
  EXPECT_EQ(sc_field_config_check(&b), SC_ERR_ARG);
  b = c;
  b.window_samples += 1;  // not a multiple of the block
  EXPECT_EQ(sc_field_config_check(&b), SC_ERR_ARG);
  b = c;
  b.rev_positions = 3;
  EXPECT_EQ(sc_field_config_check(&b), SC_ERR_ARG);
  b = c;
  b.gyr_density_rad_s = 0;
  EXPECT_EQ(sc_field_config_check(&b), SC_ERR_ARG);
  b = c;
  b.latitude_rad = 900000000;  // > pi/2
  EXPECT_EQ(sc_field_config_check(&b), SC_ERR_ARG);
  sc_field_t f;
  EXPECT_EQ(sc_field_start_zero_rate(&f, &b), SC_ERR_ARG);
}

// Over 200 seeds the recovered bias lies within its reported 3 sigma in >= 99 % of the axes,
// and the normalised error has an RMS of 0.8..1.25 (the uncertainty is honest, not inflated).
// 50 Hz and 20 s windows keep this at a few seconds under ASan; bench_field runs the default
// 30 s windows at 200 Hz over 1000 seeds.
TEST(Field, ZeroRateUncertaintyIsHonestOver200Seeds) {
  int accepted = 0, inside = 0, total = 0;
  double sum_z2 = 0;
  for (uint32_t seed = 1; seed <= 200; ++seed) {
    sc_field_result_t r;
    Eigen::Vector3d truth;
    if (zero_rate(seed, &r, &truth, nullptr, 50, 20) != SC_FIELD_DONE) continue;
    ++accepted;
    EXPECT_EQ(r.sample_count, 20u * 50u);
    EXPECT_EQ(r.positions, 1u);
    Eigen::Vector3d err = bias_of(r) - truth, sig = sigma_of(r);
    for (int i = 0; i < 3; ++i) {
      ASSERT_GT(sig[i], 0);
      double z = err[i] / sig[i];
      sum_z2 += z * z;
      inside += std::fabs(z) <= 3.0;
      ++total;
    }
  }
  EXPECT_GE(accepted, 198);  // a session at rest is (almost) never rejected
  double rms = std::sqrt(sum_z2 / total);
  EXPECT_GE(double(inside) / total, 0.99);
  EXPECT_GE(rms, 0.8);
  EXPECT_LE(rms, 1.25);
  RecordProperty("normalised_rms", std::to_string(rms));
  std::printf("zero-rate: %d/200 accepted, %.2f %% inside 3 sigma, normalised RMS %.3f\n", accepted,
              100.0 * inside / total, rms);
}

TEST(Field, ResultQualityFields) {
  sc_field_result_t r;
  Eigen::Vector3d truth;
  ASSERT_EQ(zero_rate(3, &r, &truth), SC_FIELD_DONE);
  // residual sigma ~ density * sqrt(fs) (plus a little vibration)
  double expect = 0.003 * kDeg * std::sqrt(double(kRate));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(q22(r.residual_sigma_rad_s[i]), expect, 0.1 * expect);
    // bias sigma ~ density / sqrt(T)
    EXPECT_NEAR(q22(r.sigma_rad_s[i]), 0.003 * kDeg / std::sqrt(30.0), 0.05 * expect);
  }
  Eigen::Vector3d up(q29(r.up[0]), q29(r.up[1]), q29(r.up[2]));
  EXPECT_NEAR(up.norm(), 1.0, 1e-6);
  // the vertical Earth rate subtracted: W_e sin(45 deg) along up
  Eigen::Vector3d ev(q22(r.earth_vertical_rad_s[0]), q22(r.earth_vertical_rad_s[1]),
                     q22(r.earth_vertical_rad_s[2]));
  EXPECT_NEAR(ev.norm(), SC_EARTH_RATE_RAD_S * std::sin(kLat), 1e-6);
}

// Motion during the window: rejected, with a motion reason, and no result.
TEST(Field, RotationOfHalfADegreePerSecondIsRejected) {
  struct Case {
    Eigen::Vector3d axis;
    double t0, t1;
  } cases[] = {
      {Eigen::Vector3d::UnitX(), 12, 16},  // 4 s about a horizontal axis (2 deg)
      {Eigen::Vector3d::UnitZ(), 12, 17},  // 5 s about the vertical
      {Eigen::Vector3d::UnitZ(), 0, 40},   // a steady turn about the vertical, whole window
      {Eigen::Vector3d(1, 1, 0).normalized(), 0, 40},
  };
  for (const auto &c : cases) {
    for (uint32_t seed = 1; seed <= 3; ++seed) {
      ImuSim sim(seed, kRate, kLat);
      sc_field_config_t cfg = sim_config(kRate, kLat);
      sc_field_t f;
      ASSERT_EQ(sc_field_start_zero_rate(&f, &cfg), SC_OK);
      sc_field_state_t st = SC_FIELD_MEASURE;
      for (uint32_t k = 0; st == SC_FIELD_MEASURE; ++k) {
        double t = double(k) / kRate;
        sim.set_motion(t >= c.t0 && t < c.t1 ? Eigen::Vector3d(c.axis * 0.5 * kDeg)
                                             : Eigen::Vector3d::Zero());
        sc_comp_sample_t s = sim.next();
        st = sc_field_feed(&f, &s);
      }
      EXPECT_TRUE(st == SC_FIELD_ABORTED || st == SC_FIELD_REJECTED);
      sc_field_result_t r;
      EXPECT_EQ(sc_field_result(&f, &r), SC_ERR_MOTION) << sc_field_reason_str(sc_field_reason(&f));
      EXPECT_NE(sc_field_reason(&f), SC_FIELD_OK);
      if (seed == 1) std::printf("%s\n", sc_field_reason_str(sc_field_reason(&f)));
    }
  }
}

// A very slow steady tilt about a horizontal axis (1.8 deg/h: a suspension settling; far below
// the plausible bias, and its ramp too small for the variance gates) is caught by the
// gravity-direction gate. A faster one (72 deg/h) too.
TEST(Field, SlowTiltIsRejectedByTheGravityDirectionGate) {
  ImuSim sim(4, kRate, kLat);
  sc_field_config_t cfg = sim_config(kRate, kLat);
  sc_field_t f;
  ASSERT_EQ(sc_field_start_zero_rate(&f, &cfg), SC_OK);
  sim.set_motion(Eigen::Vector3d(1, 0, 0) * 0.0005 * kDeg);
  EXPECT_EQ(feed(&f, sim, cfg.window_samples), SC_FIELD_REJECTED);
  EXPECT_EQ(sc_field_reason(&f), SC_FIELD_R_TILT);
  ImuSim faster(4, kRate, kLat);
  ASSERT_EQ(sc_field_start_zero_rate(&f, &cfg), SC_OK);
  faster.set_motion(Eigen::Vector3d(1, 0, 0) * 0.02 * kDeg);
  EXPECT_EQ(feed(&f, faster, cfg.window_samples), SC_FIELD_REJECTED);
  // the same session without the turn is accepted
  ImuSim still(4, kRate, kLat);
  ASSERT_EQ(sc_field_start_zero_rate(&f, &cfg), SC_OK);
  EXPECT_EQ(feed(&f, still, cfg.window_samples), SC_FIELD_DONE);
}

TEST(Field, AccelerometerBumpOfFiftyMilliGIsRejected) {
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    ImuSim sim(seed, kRate, kLat);
    sc_field_config_t cfg = sim_config(kRate, kLat);
    sc_field_t f;
    ASSERT_EQ(sc_field_start_zero_rate(&f, &cfg), SC_OK);
    sc_field_state_t st = SC_FIELD_MEASURE;
    for (uint32_t k = 0; st == SC_FIELD_MEASURE; ++k) {
      double t = double(k) / kRate;
      sim.set_bump(t >= 20 && t < 20.2 ? Eigen::Vector3d(0.05 * kG, 0, 0)
                                       : Eigen::Vector3d(0, 0, 0));
      sc_comp_sample_t s = sim.next();
      st = sc_field_feed(&f, &s);
    }
    EXPECT_EQ(st, SC_FIELD_ABORTED);
    EXPECT_EQ(sc_field_reason(&f), SC_FIELD_R_ACC_SPIKE);
  }
}

TEST(Field, SaturatedSampleAborts) {
  ImuSim sim(1, kRate, kLat);
  sc_field_config_t cfg = sim_config(kRate, kLat);
  sc_field_t f;
  ASSERT_EQ(sc_field_start_zero_rate(&f, &cfg), SC_OK);
  feed(&f, sim, 100);
  sc_comp_sample_t s = sim.next();
  s.flags = SC_FLAG_SATURATED;
  EXPECT_EQ(sc_field_feed(&f, &s), SC_FIELD_ABORTED);
  EXPECT_EQ(sc_field_reason(&f), SC_FIELD_R_SATURATED);
}

// At 45 deg latitude the zero-rate keeps the horizontal Earth rate (10.6 deg/h) in its bias;
// the reversal removes it and reports what it saw.
TEST(Field, ZeroRateKeepsHorizontalEarthRateReversalRemovesIt) {
  const double eh_expect = 15.041 * std::cos(kLat);  // deg/h
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    // zero-rate: error against the true bias alone is the horizontal Earth rate
    sc_field_result_t zr;
    Eigen::Vector3d truth_zr, eh;
    ASSERT_EQ(zero_rate(seed, &zr, &truth_zr, &eh), SC_FIELD_DONE);
    Eigen::Vector3d err_zr = bias_of(zr) - (truth_zr - eh);
    EXPECT_NEAR(eh.norm() / kDph, eh_expect, 0.01);
    EXPECT_NEAR(err_zr.norm() / kDph, eh_expect, 4 * sigma_of(zr).norm() / kDph);

    // reversal
    ImuSim sim(seed + 1000, kRate, kLat);
    sc_field_config_t cfg = sim_config(kRate, kLat);
    sc_field_t f;
    ASSERT_EQ(sc_field_start_reversal(&f, &cfg), SC_OK);
    Eigen::Vector3d truth;
    ASSERT_EQ(run_reversal(&f, sim, cfg, M_PI, 0, &truth), SC_FIELD_DONE)
        << sc_field_reason_str(sc_field_reason(&f));
    sc_field_result_t r;
    ASSERT_EQ(sc_field_result(&f, &r), SC_OK);
    EXPECT_EQ(r.positions, 2u);
    EXPECT_EQ(r.source, SC_FIELD_SRC_REVERSAL2);
    Eigen::Vector3d err = bias_of(r) - truth, sig = sigma_of(r);
    for (int i = 0; i < 3; ++i) EXPECT_LE(std::fabs(err[i]), 4 * sig[i]) << "axis " << i;
    EXPECT_NEAR(std::fabs(q29(r.rotation_rad[0])), M_PI, 2 * kDeg);
    Eigen::Vector3d h(q22(r.earth_horizontal_rad_s[0]), q22(r.earth_horizontal_rad_s[1]),
                      q22(r.earth_horizontal_rad_s[2]));
    EXPECT_NEAR(h.norm() / kDph, eh_expect,
                4 * std::sqrt(3.0) * q22(r.earth_horizontal_sigma_rad_s) / kDph);
  }
}

// Without noise the reversal's Earth-rate residual is only arithmetic: far below the noise.
TEST(Field, ReversalResidualWithoutNoiseIsTiny) {
  SimNoise quiet;
  ImuSim sim(7, kRate, kLat, quiet);
  sim.set_noise_scale(0.0);
  sc_field_config_t cfg = sim_config(kRate, kLat);
  sc_field_t f;
  ASSERT_EQ(sc_field_start_reversal(&f, &cfg), SC_OK);
  Eigen::Vector3d truth;
  ASSERT_EQ(run_reversal(&f, sim, cfg, M_PI, 0, &truth), SC_FIELD_DONE);
  sc_field_result_t r;
  sc_field_result(&f, &r);
  Eigen::Vector3d err = bias_of(r) - truth;
  // Gauss-Markov bias instability still wanders between the poses; its part is below 0.1 deg/h
  EXPECT_LT(err.norm() / kDph, 0.3);
  EXPECT_LT(err.norm(), 0.3 * sigma_of(r).minCoeff() * 3);
}

TEST(Field, FourPositionReversal) {
  ImuSim sim(11, kRate, kLat);
  sc_field_config_t cfg = sim_config(kRate, kLat);
  cfg.rev_positions = 4;
  sc_field_t f;
  ASSERT_EQ(sc_field_start_reversal(&f, &cfg), SC_OK);
  Eigen::Vector3d truth;
  ASSERT_EQ(run_reversal(&f, sim, cfg, M_PI / 2, 0, &truth), SC_FIELD_DONE)
      << sc_field_reason_str(sc_field_reason(&f));
  sc_field_result_t r;
  ASSERT_EQ(sc_field_result(&f, &r), SC_OK);
  EXPECT_EQ(r.positions, 4u);
  EXPECT_EQ(r.sample_count, 4u * cfg.window_samples);
  Eigen::Vector3d err = bias_of(r) - truth, sig = sigma_of(r);
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::fabs(err[i]), 4 * sig[i]);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::fabs(q29(r.rotation_rad[k])), M_PI / 2, 2 * kDeg);
}

TEST(Field, ReversalRejectsWrongRotations) {
  sc_field_config_t cfg = sim_config(kRate, kLat);
  {  // only 100 deg: turned more than half way, but not 180 +- 10
    ImuSim sim(21, kRate, kLat);
    sc_field_t f;
    ASSERT_EQ(sc_field_start_reversal(&f, &cfg), SC_OK);
    EXPECT_EQ(run_reversal(&f, sim, cfg, 100 * kDeg, 0, nullptr), SC_FIELD_REJECTED);
    EXPECT_EQ(sc_field_reason(&f), SC_FIELD_R_ROT_ANGLE);
    sc_field_result_t r;
    EXPECT_EQ(sc_field_result(&f, &r), SC_ERR_REJECTED);
  }
  {  // 180 deg about the vertical plus a 5 deg tilt: the gravity direction moved
    ImuSim sim(22, kRate, kLat);
    sc_field_t f;
    ASSERT_EQ(sc_field_start_reversal(&f, &cfg), SC_OK);
    EXPECT_EQ(run_reversal(&f, sim, cfg, M_PI, 5 * kDeg, nullptr), SC_FIELD_REJECTED);
    EXPECT_EQ(sc_field_reason(&f), SC_FIELD_R_ROT_TILT);
  }
  {  // never turned: times out
    ImuSim sim(23, kRate, kLat);
    sc_field_t f;
    ASSERT_EQ(sc_field_start_reversal(&f, &cfg), SC_OK);
    sc_field_state_t st = feed(&f, sim, cfg.window_samples + 10);
    EXPECT_EQ(st, SC_FIELD_ROTATE);
    st = feed(&f, sim, cfg.rev_rotate_timeout_samples + 10);
    EXPECT_EQ(st, SC_FIELD_ABORTED);
    EXPECT_EQ(sc_field_reason(&f), SC_FIELD_R_TIMEOUT);
    sc_field_result_t r;
    EXPECT_EQ(sc_field_result(&f, &r), SC_ERR_TIMEOUT);
  }
}

// Only an accepted result reaches the store; a rejected or aborted one changes nothing.
TEST(Field, CommitOnlyWhenAccepted) {
  FlashEmul flash(1024, 4, 8);
  sc_flash_t fl = flash.flash();
  sc_store_t store;
  ASSERT_EQ(sc_store_mount(&store, &fl), SC_OK);
  sc_field_config_t cfg = sim_config(kRate, kLat);

  ImuSim bad(31, kRate, kLat);
  sc_field_t f;
  ASSERT_EQ(sc_field_start_zero_rate(&f, &cfg), SC_OK);
  feed(&f, bad, 50);
  sc_field_abort(&f);
  EXPECT_EQ(sc_field_state(&f), SC_FIELD_ABORTED);
  auto before = flash.mem();
  EXPECT_EQ(sc_field_commit(&f, &store), SC_ERR_STATE);
  EXPECT_EQ(flash.mem(), before);
  sc_field_bias_t b;
  EXPECT_EQ(sc_store_field_read(&store, &b), SC_ERR_EMPTY);

  ImuSim good(32, kRate, kLat);
  ASSERT_EQ(sc_field_start_zero_rate(&f, &cfg), SC_OK);
  ASSERT_EQ(feed(&f, good, cfg.window_samples), SC_FIELD_DONE);
  EXPECT_EQ(sc_field_progress_pct(&f), 100u);
  ASSERT_EQ(sc_field_commit(&f, &store), SC_OK);
  ASSERT_EQ(sc_store_mount(&store, &fl), SC_OK);  // reboot
  ASSERT_EQ(sc_store_field_read(&store, &b), SC_OK);
  sc_field_result_t r;
  sc_field_result(&f, &r);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(b.bias_rad_s[i], r.bias_rad_s[i]);
    EXPECT_GE(b.sigma_rad_s[i], r.sigma_rad_s[i]);  // plus the bias instability
  }
  EXPECT_EQ(b.source, SC_FIELD_SRC_ZERO_RATE);
}
