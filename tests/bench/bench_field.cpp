// strapcal bench — in-field routines on simulated sessions (test_field_sim.hpp) with the
// default windows (30 s at 200 Hz): honesty of the bias uncertainty over 1000 seeds, the
// horizontal Earth rate a zero-rate leaves at 45 deg latitude, and the residual of the reversal.
#include <cmath>
#include <cstdio>

#include "sc/field.h"
#include "test_field_sim.hpp"

using namespace sc_test;

namespace {
constexpr uint32_t kRate = 200;
constexpr double kLat = 45.0 * kDeg;

void bench(const char *name, double v, const char *unit = "") {
  std::printf("BENCH %s %.6g %s\n", name, v, unit);
}

Eigen::Vector3d v22(const int32_t *p) { return {q22(p[0]), q22(p[1]), q22(p[2])}; }
}  // namespace

int main() {
  int fail = 0;
  // 1. Zero-rate over 1000 seeds: normalised error (error / reported sigma), all three axes.
  {
    const int seeds = 1000;
    int accepted = 0, inside = 0, n = 0;
    double z2 = 0, z2_z = 0, e2 = 0, eh_sum = 0, sig_sum = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      ImuSim sim(uint32_t(seed), kRate, kLat);
      sc_field_config_t cfg = sim_config(kRate, kLat);
      sc_field_t f;
      sc_field_start_zero_rate(&f, &cfg);
      Eigen::Vector3d bsum = Eigen::Vector3d::Zero();
      uint64_t k = 0;
      sc_field_state_t st = SC_FIELD_MEASURE;
      while (st == SC_FIELD_MEASURE) {
        sc_comp_sample_t s = sim.next();
        bsum += sim.bias_now();
        ++k;
        st = sc_field_feed(&f, &s);
      }
      if (st != SC_FIELD_DONE) continue;
      ++accepted;
      sc_field_result_t r;
      sc_field_result(&f, &r);
      Eigen::Vector3d up = sim.up_body(), e = sim.earth_body();
      Eigen::Vector3d eh = e - up * up.dot(e);
      Eigen::Vector3d bias = v22(r.bias_rad_s), sig = v22(r.sigma_rad_s);
      Eigen::Vector3d err = bias - (bsum / double(k) + eh);  // truth keeps the horizontal part
      for (int i = 0; i < 3; ++i) {
        double z = err[i] / sig[i];
        z2 += z * z;
        inside += std::fabs(z) <= 3;
        e2 += err[i] * err[i];
        sig_sum += sig[i];
        ++n;
      }
      z2_z += (err[2] / sig[2]) * (err[2] / sig[2]);
      // error against the true bias alone, along the horizontal Earth rate: what is left in
      eh_sum += (bias - bsum / double(k)).dot(eh.normalized());
    }
    const double rms = std::sqrt(z2 / n);
    bench("field_bias_z_rms", rms, "(normalised error RMS, 1 = honest sigma)");
    bench("field_bias_z_rms_axis_z", std::sqrt(z2_z / accepted));
    bench("field_bias_within_3sigma_pct", 100.0 * inside / n, "%");
    bench("field_bias_error_rms_dph", std::sqrt(e2 / n) / kDph, "deg/h");
    bench("field_bias_sigma_dph", sig_sum / n / kDph, "deg/h");
    bench("field_zero_rate_accepted_pct", 100.0 * accepted / seeds, "%");
    bench("zero_rate_earth_rate_error_dph", eh_sum / accepted / kDph, "deg/h");
    bench("earth_rate_horizontal_dph", 15.041067 * std::cos(kLat), "deg/h (expected)");
    if (rms < 0.8 || rms > 1.25 || double(inside) / n < 0.99) fail = 1;
  }
  // 2. Reversal over 200 seeds: its error projected on the horizontal Earth-rate direction of
  //    pose 1; the mean over the seeds is the Earth-rate residual (noise averages out), to be
  //    compared with the bias's own 1-sigma.
  {
    const int seeds = 200;
    int accepted = 0;
    double proj_sum = 0, sig_sum = 0, z2 = 0, eh_meas = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      ImuSim sim(uint32_t(5000 + seed), kRate, kLat);
      sc_field_config_t cfg = sim_config(kRate, kLat);
      Eigen::Vector3d up = sim.up_body(), e = sim.earth_body();
      Eigen::Vector3d dir = (e - up * up.dot(e)).normalized();
      sc_field_t f;
      sc_field_start_reversal(&f, &cfg);
      Eigen::Vector3d truth;
      if (run_reversal(&f, sim, cfg, M_PI, 0, &truth) != SC_FIELD_DONE) continue;
      ++accepted;
      sc_field_result_t r;
      sc_field_result(&f, &r);
      Eigen::Vector3d err = v22(r.bias_rad_s) - truth, sig = v22(r.sigma_rad_s);
      proj_sum += err.dot(dir);
      sig_sum += sig.mean();
      for (int i = 0; i < 3; ++i) z2 += (err[i] / sig[i]) * (err[i] / sig[i]);
      eh_meas += v22(r.earth_horizontal_rad_s).norm();
    }
    const double resid = std::fabs(proj_sum / accepted) / kDph;
    const double sigma = sig_sum / accepted / kDph;
    bench("reversal_earth_rate_residual_dph", resid, "deg/h (mean over seeds)");
    bench("reversal_bias_sigma_dph", sigma, "deg/h (the bias's own 1-sigma)");
    bench("reversal_bias_z_rms", std::sqrt(z2 / (3.0 * accepted)));
    bench("reversal_earth_rate_seen_dph", eh_meas / accepted / kDph, "deg/h");
    bench("reversal_accepted_pct", 100.0 * accepted / seeds, "%");
    if (!(resid < sigma)) fail = 1;
  }
  // 3. Noise-free reversal: the residual is arithmetic only (plus bias instability wander).
  {
    ImuSim sim(77, kRate, kLat);
    sim.set_noise_scale(0.0);
    sc_field_config_t cfg = sim_config(kRate, kLat);
    Eigen::Vector3d up = sim.up_body(), e = sim.earth_body();
    Eigen::Vector3d dir = (e - up * up.dot(e)).normalized();
    sc_field_t f;
    sc_field_start_reversal(&f, &cfg);
    Eigen::Vector3d truth;
    if (run_reversal(&f, sim, cfg, M_PI, 0, &truth) == SC_FIELD_DONE) {
      sc_field_result_t r;
      sc_field_result(&f, &r);
      bench("reversal_earth_rate_residual_noise_free_dph",
            std::fabs((v22(r.bias_rad_s) - truth).dot(dir)) / kDph, "deg/h");
    } else {
      fail = 1;
    }
  }
  return fail;
}
