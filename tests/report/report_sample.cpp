// Builds a sample ReportInput from simulated sessions and writes the HTML report, for the
// headless-Chromium check (tests/report/stage.cmake). It does not need the fit: "after" uses
// the simulator's truth parameters (the report says so in its warnings), which is what a
// perfect fit would give, so every plot has real data behind it.
//   report_sample OUT.html
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

#include "noise/allan.hpp"
#include "report/report.hpp"
#include "sim/sim.hpp"

namespace {

double norm3(const double v[3]) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// Mean specific force and rate over samples [b, e) of the session, raw (nominal weights) or
// compensated with p; also the mean temperature.
void rest_means(const sc::sim::SimResult &r, const sc_params_t &p, std::size_t b, std::size_t e,
                bool comp, double f[3], double w[3], double *t) {
  f[0] = f[1] = f[2] = w[0] = w[1] = w[2] = *t = 0;
  for (std::size_t i = b; i < e; ++i) {
    const auto &s = r.session.samples[i];
    double a[3], g[3];
    if (comp) {
      sc_ref_compensate(&p, s.acc, s.gyr, s.temp_degc, a, g);
    } else {
      for (int k = 0; k < 3; ++k)
        a[k] = s.acc[k] * p.acc.lsb_weight, g[k] = s.gyr[k] * p.gyr.lsb_weight;
    }
    for (int k = 0; k < 3; ++k) f[k] += a[k], w[k] += g[k];
    *t += s.temp_degc;
  }
  const double n = static_cast<double>(e - b);
  for (int k = 0; k < 3; ++k) f[k] /= n, w[k] /= n;
  *t /= n;
}

// Angle between the gravity direction of the next rest and the previous one carried through the
// motion by the integrated rate (first-order quaternion steps, renormalised).
double direction_error_deg(const sc::sim::SimResult &r, const sc_params_t &p, bool comp,
                           std::size_t rest0_b, std::size_t rest0_e, std::size_t b, std::size_t e,
                           std::size_t rest1_b, std::size_t rest1_e) {
  double f0[3], f1[3], w[3], t;
  rest_means(r, p, rest0_b, rest0_e, comp, f0, w, &t);
  rest_means(r, p, rest1_b, rest1_e, comp, f1, w, &t);
  double q[4] = {1, 0, 0, 0};
  const double dt = 1.0 / 100.0;
  for (std::size_t i = b; i < e; ++i) {
    const auto &s = r.session.samples[i];
    double a[3], g[3];
    if (comp)
      sc_ref_compensate(&p, s.acc, s.gyr, s.temp_degc, a, g);
    else
      for (int k = 0; k < 3; ++k) g[k] = s.gyr[k] * p.gyr.lsb_weight;
    const double h[3] = {0.5 * g[0] * dt, 0.5 * g[1] * dt, 0.5 * g[2] * dt};
    const double n[4] = {q[0] - q[1] * h[0] - q[2] * h[1] - q[3] * h[2],
                         q[1] + q[0] * h[0] + q[2] * h[2] - q[3] * h[1],
                         q[2] + q[0] * h[1] + q[3] * h[0] - q[1] * h[2],
                         q[3] + q[0] * h[2] + q[1] * h[1] - q[2] * h[0]};
    const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] + n[3] * n[3]);
    for (int k = 0; k < 4; ++k) q[k] = n[k] / nn;
  }
  double pred[3];
  sc::sim::quat_rotate_inv(q, f0, pred);
  const double c =
      (pred[0] * f1[0] + pred[1] * f1[1] + pred[2] * f1[2]) / (norm3(pred) * norm3(f1));
  return std::acos(std::min(1.0, std::max(-1.0, c))) * 180.0 / M_PI;
}

double poly(const double *c, int n, double dt) {
  double v = 0;
  for (int k = n - 1; k >= 0; --k) v = v * dt + c[k];
  return v;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: report_sample OUT.html\n");
    return 2;
  }
  try {
    const sc_params_t truth = sc::sim::random_unit(7);
    sc::sim::Config cfg;
    cfg.rate_hz = 100;
    cfg.seed = 7;
    const auto plan = sc::sim::thermal_plan({0, 25, 50}, 25.0, 5.0);
    const auto res = sc::sim::simulate(truth, plan, cfg);
    sc::report::ReportInput in;
    in.title = "strapcal calibration report (sample)";
    in.serial = std::string(truth.serial, strnlen(truth.serial, SC_SERIAL_LEN));
    in.session_source = "simulated: thermal plan 0/25/50 degC, seed 7";
    in.summary.push_back({"samples", std::to_string(res.session.samples.size())});
    in.summary.push_back({"local gravity", std::to_string(res.g_mps2) + " m/s^2"});
    in.warnings.push_back(
        "sample report: 'after' uses the simulator's truth parameters, not a fit");
    in.warnings.push_back("temperature points are truth + the measured residual of each rest");

    const auto &iv = res.intervals;
    int pose = 0, motion = 0;
    long prev_rest = -1;
    for (std::size_t k = 0; k < iv.size(); ++k) {
      if (iv[k].kind != sc::sim::Segment::Kind::Rest || iv[k].end - iv[k].begin < 50) continue;
      // Skip the first and last 0.2 s of a rest (the sensor settles).
      const std::size_t b = iv[k].begin + 20, e = iv[k].end - 20;
      double fr[3], wr[3], fc[3], wc[3], t;
      rest_means(res, truth, b, e, false, fr, wr, &t);
      rest_means(res, truth, b, e, true, fc, wc, &t);
      in.poses.push_back({pose++, iv[k].t_begin_s, iv[k].t_end_s, t, norm3(fr) - res.g_mps2,
                          norm3(fc) - res.g_mps2});
      const double dT =
          std::min(std::max(t, truth.t_min_degc), truth.t_max_degc) - truth.t_ref_degc;
      if (in.temperature.empty()) {
        in.temperature.resize(2);
        in.temperature[0].title = "gyroscope bias";
        in.temperature[0].unit = "deg/s";
        in.temperature[1].title = "accelerometer scale error";
        in.temperature[1].unit = "ppm";
        for (auto &td : in.temperature) {
          td.t_ref_degc = truth.t_ref_degc;
          td.t_min_degc = truth.t_min_degc;
          td.t_max_degc = truth.t_max_degc;
        }
      }
      for (int a = 0; a < 3; ++a) {
        const auto ax = static_cast<std::size_t>(a);
        const double true_rate = iv[k].w_body_rad_s[a];
        in.temperature[0].axes[ax].temp_degc.push_back(t);
        in.temperature[0].axes[ax].value.push_back(
            (poly(truth.gyr.bias[a], 4, dT) + (wc[a] - true_rate)) * 180.0 / M_PI);
        in.temperature[1].axes[ax].temp_degc.push_back(t);
        in.temperature[1].axes[ax].value.push_back(
            (truth.acc.scale_tc[a][0] * dT + truth.acc.scale_tc[a][1] * dT * dT) * 1e6);
      }
      if (prev_rest >= 0) {
        const auto &r0 = iv[static_cast<std::size_t>(prev_rest)];
        const std::size_t mb = r0.end, me = iv[k].begin;
        if (me > mb && me - mb < 1000)
          in.motions.push_back(
              {motion++, pose - 2, pose - 1,
               direction_error_deg(res, truth, false, r0.begin + 20, r0.end - 20, mb, me, b, e),
               direction_error_deg(res, truth, true, r0.begin + 20, r0.end - 20, mb, me, b, e)});
      }
      prev_rest = static_cast<long>(k);
    }
    for (int a = 0; a < 3; ++a) {
      const auto ax = static_cast<std::size_t>(a);
      for (int j = 0; j < 4; ++j)
        in.temperature[0].axes[ax].coeffs.push_back(truth.gyr.bias[a][j] * 180.0 / M_PI);
      in.temperature[1].axes[ax].coeffs = {0, truth.acc.scale_tc[a][0] * 1e6,
                                           truth.acc.scale_tc[a][1] * 1e6};
    }

    // Allan deviation of a ten-minute static simulated session.
    sc::sim::Config sc_cfg = cfg;
    sc_cfg.seed = 8;
    const auto st = sc::sim::simulate(truth, sc::sim::static_plan(600.0), sc_cfg);
    in.allan = sc::noise::analyse_session(st.session, sc::noise::AllanOptions{},
                                          truth.acc.lsb_weight, truth.gyr.lsb_weight);
    const auto nm = sc::noise::noise_model(*in.allan);

    const char *ax = "xyz";
    double rest_s = 0;
    for (const auto &p : in.poses) rest_s += p.t_end_s - p.t_start_s;
    for (int a = 0; a < 3; ++a) {
      const auto i = static_cast<std::size_t>(a);
      in.params.push_back({std::string("acc.bias.") + ax[a] + ".c0", truth.acc.bias[a][0],
                           nm.acc_density_mps2[i] / std::sqrt(rest_s), "m/s^2"});
      in.params.push_back({std::string("acc.m.") + ax[a] + ax[a], truth.acc.m[a][a], -1, "1"});
      in.params.push_back({std::string("gyr.bias.") + ax[a] + ".c0", truth.gyr.bias[a][0],
                           nm.gyr_density_rad_s[i] / std::sqrt(rest_s), "rad/s"});
      in.params.push_back({std::string("gyr.m.") + ax[a] + ax[a], truth.gyr.m[a][a], -1, "1"});
    }
    sc::report::write_report(argv[1], in);
    std::printf("wrote %s: %zu poses, %zu motions, %zu temperature plots, Allan %zu curves\n",
                argv[1], in.poses.size(), in.motions.size(), in.temperature.size(),
                in.allan->curves.size());
    return 0;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "report_sample: %s\n", e.what());
    return 1;
  }
}
