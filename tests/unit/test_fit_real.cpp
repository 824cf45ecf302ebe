// The fit on sessions recorded by other people with real parts (tests/data/real/, read through
// `strapcal import` options alone), with the default options a user starts with (no --lat,
// no weights, orders auto). The figures asserted are the ones measured and written in
// docs/fit.md ("Real sessions"), with a margin.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fit/detect.hpp"
#include "fit/evaluate.hpp"
#include "fit/fit.hpp"
#include "fit/motion.hpp"
#include "real_sessions.hpp"

namespace {

struct Figures {
  double g_rms = 0, dir_rms = 0, rest_dph = 0;
};

Figures figures(const sc::fit::FitResult &r) {
  Figures f;
  for (const auto &p : r.poses) f.g_rms += p.g_err_after_mps2 * p.g_err_after_mps2;
  f.g_rms = std::sqrt(f.g_rms / static_cast<double>(r.poses.size()));
  int n = 0;
  for (const auto &m : r.motions)
    if (m.used) {
      f.dir_rms += m.dir_err_after_deg * m.dir_err_after_deg;
      ++n;
    }
  f.dir_rms = std::sqrt(f.dir_rms / n);
  f.rest_dph = r.rest_rate_rms_rad_s * 180 / M_PI * 3600;
  return f;
}

const sc::fit::ParamEntry &entry(const sc::fit::FitResult &r, const std::string &name) {
  for (const auto &e : r.entries)
    if (e.name == name) return e;
  throw std::runtime_error("no entry " + name);
}

// Five MPU-9150 sessions: every one fits with the default options, with residuals at the
// level of the parts' noise, and the five are five units (their biases differ by hundreds of
// sigmas), not repeats of one.
TEST(FitReal, MikoffMpu9150FiveUnits) {
  std::vector<sc::fit::FitResult> fits;
  for (const auto &rs : sc::test::real_multiposition_sessions()) {
    if (rs.file.rfind("mikoff", 0) != 0) continue;
    const auto r = sc::fit::fit_session(sc::test::load_real(rs), sc::fit::FitOptions{});
    const Figures f = figures(r);
    std::printf("%s: %zu poses, |a|-g %.4g m/s^2, direction %.3g deg, rest %.4g deg/h\n",
                rs.file.c_str(), r.poses.size(), f.g_rms, f.dir_rms, f.rest_dph);
    EXPECT_EQ(r.method, sc::fit::FitMethod::Scalar);
    EXPECT_GE(r.poses.size(), 20u);
    EXPECT_LT(f.g_rms, 0.004);
    EXPECT_LT(f.dir_rms, 0.25);
    // 1 LSB of this gyro is 0.00106 rad/s = 219 deg/h: the rest rate is at that level.
    EXPECT_LT(f.rest_dph, 400.0);
    fits.push_back(r);
  }
  ASSERT_EQ(fits.size(), 5u);
  // Different units: the z accelerometer bias of imu0 and imu3 differ by > 100 combined sigmas.
  const auto &a = entry(fits[0], "acc.bias.z.c0"), &b = entry(fits[3], "acc.bias.z.c0");
  EXPECT_GT(std::abs(a.value - b.value) / std::hypot(a.sigma, b.sigma), 100.0);
}

// The MPU-6050 session (10 rests, gyro saturating in turns, counts of unknown weight): fitted,
// and its gyro checked on the separate "90 deg" turn about x of the same board.
TEST(FitReal, Mpu6050CalibrationAndTheNinetyDegreeTurn) {
  const auto all = sc::test::real_multiposition_sessions();
  const auto r = sc::fit::fit_session(sc::test::load_real(all.back()), sc::fit::FitOptions{});
  const Figures f = figures(r);
  std::printf("MPU-6050: %zu poses, |a|-g %.4g m/s^2, direction %.3g deg, rest %.4g deg/h\n",
              r.poses.size(), f.g_rms, f.dir_rms, f.rest_dph);
  EXPECT_GE(r.poses.size(), 10u);
  EXPECT_LT(f.g_rms, 0.001);
  EXPECT_LT(f.dir_rms, 2.5);

  sc::test::RealSession rot = all.back();
  rot.file = "tomisuarez2_mpu6050/imu_90_x_rot.csv";
  const sc::Session s = sc::test::load_real(rot);
  const sc_params_t p = sc::fit::params_for_session(r.params, s);
  sc::fit::DetectOptions dopt;
  dopt.require_initial_rest = false;
  const auto det = sc::fit::detect_static(s, dopt);
  ASSERT_GE(det.statics.size(), 2u);
  const std::size_t i0 = det.statics.front().last - 1, i1 = det.statics.back().first;
  auto rate = [&](std::size_t i, double w[3]) {
    double ra[3], rg[3], a[3];
    for (int k = 0; k < 3; ++k) {
      ra[k] = s.samples[i].acc[k];
      rg[k] = s.samples[i].gyr[k];
    }
    sc_ref_compensate(&p, ra, rg, p.t_ref_degc, a, w);
  };
  sc::fit::Quat q;
  double w0[3], w1[3], wm[3];
  rate(i0, w0);
  for (std::size_t i = i0; i < i1; ++i) {
    rate(i + 1, w1);
    for (int k = 0; k < 3; ++k) wm[k] = 0.5 * (w0[k] + w1[k]);
    sc::fit::rk4_step(q, w0, wm, w1, s.samples[i + 1].t_s - s.samples[i].t_s);
    for (int k = 0; k < 3; ++k) w0[k] = w1[k];
  }
  const Eigen::Matrix3d R = sc::fit::quat_to_matrix(q);
  const double angle = std::acos(std::clamp((R.trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
  // The reference is the session's own: the gravity direction of the first rest carried
  // through the turn must land on that of the last rest (the file's turn is hand-made: the
  // rests' gravity directions are ~100 deg apart, not 90).
  const auto ev = sc::fit::evaluate(s, det, p, sc::fit::kStandardGravity_mps2);
  sc_params_t nominal;
  sc_params_identity(&nominal, p.acc.lsb_weight, 1.0 / 131.0 * M_PI / 180.0);  // datasheet
  nominal.t_min_degc = -1e9;
  nominal.t_max_degc = 1e9;
  const auto ev0 = sc::fit::evaluate(s, det, nominal, sc::fit::kStandardGravity_mps2);
  std::printf(
      "turn: %.3f deg integrated after calibration; gravity direction after the turn: "
      "%.3f deg (datasheet weight only: %.3f deg)\n",
      angle, ev.dir_rms_deg, ev0.dir_rms_deg);
  EXPECT_LT(ev.dir_max_deg, ev0.dir_max_deg);
}

}  // namespace
