// Fit-engine benchmark. Prints:
//   BENCH fit_z_rms <x>            rms of (estimate - truth) / sigma over every fitted parameter
//                                  of 50 default-plan seeds and 10 thermal-plan seeds
//   BENCH fit_crlb_ratio_acc <x>   accelerometer parameters of static poses with white noise
//                                  (and _no_k2: with K2 held, against the 9-term bound;
//                                  fit_k2_crlb_cost_acc: rms CRLB ratio 12-term / 9-term):
//                                  rms of (estimate - truth) / CRLB sigma over 50 seeds
//   BENCH fit_seconds <x>          fit_session() wall time on a 1-hour 1 kHz thermal session
//   BENCH fit_samples <N>          samples of that session
//   BENCH fit_peak_rss_mb <x>      peak resident set of the process (session + fit)
// plus per-group tables on stderr-free stdout lines starting with '#'.
#include <sys/resource.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <string>

#include "fit/fit.hpp"
#include "sim/sim.hpp"

namespace {

sc::sim::Config config(std::uint64_t seed, double rate, bool white_only) {
  sc::sim::Config cfg;
  cfg.rate_hz = rate;
  cfg.seed = seed;
  cfg.lat_deg = 45;
  if (white_only)
    for (int i = 0; i < 3; ++i) {
      cfg.noise.acc.bias_instability[i] = cfg.noise.acc.bias_random_walk[i] = 0;
      cfg.noise.gyr.bias_instability[i] = cfg.noise.gyr.bias_random_walk[i] = 0;
    }
  return cfg;
}

sc::fit::FitOptions options(const sc::sim::SimResult &r) {
  sc::fit::FitOptions o;
  o.g_mps2 = r.g_mps2;
  o.has_lat = true;
  o.lat_deg = r.lat_deg;
  o.acc_lsb_mps2 = r.truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = r.truth.gyr.lsb_weight;
  o.t_ref_degc = r.truth.t_ref_degc;  // coefficients compare only about the same reference
  return o;
}

struct Acc {
  double s = 0, s2 = 0;
  int n = 0;
  void add(double z) {
    s += z;
    s2 += z * z;
    ++n;
  }
  double rms() const { return n ? std::sqrt(s2 / n) : NAN; }
  double mean() const { return n ? s / n : NAN; }
};

// linear_only: K2 and G2 held (the model before they were added), for the before/after figure.
void zscores(const sc::sim::Plan &base, int seeds, std::uint64_t seed0, Acc &all,
             std::map<std::string, Acc> &groups, bool linear_only = false) {
  for (int k = 0; k < seeds; ++k) {
    const std::uint64_t seed = seed0 + static_cast<std::uint64_t>(k);
    sc::sim::Plan plan = base;
    plan.initial_rpy_deg[2] = std::fmod(137.5 * static_cast<double>(seed), 360.0);
    const auto cfg = config(seed, 100, false);
    const auto sim = sc::sim::simulate(sc::sim::random_unit(seed, cfg.sensor), plan, cfg);
    auto o = options(sim);
    o.fit_acc_k2 = o.fit_gyr_g2 = !linear_only;
    const auto fr = sc::fit::fit_session(sim.session, o);
    for (const auto &e : fr.entries) {
      if (!e.fitted) continue;
      const double z = (e.value - e.id.in(sim.truth)) / e.sigma;
      all.add(z);
      groups[base.name + ":" + e.id.group()].add(z);
    }
  }
}

// CRLB of the 9 accelerometer parameters (c0, lower M) for the scalar measurement of every
// rest of the session with white noise: Fisher information sum_k N_k / s_k^2 j_k j_k^T with
// j_k = d|a_k|/dtheta at the truth and s_k^2 the per-sample variance of |a| (white density^2 *
// rate + quantisation w^2/12, projected on the gravity direction through M).
// With k2, three more parameters (the accelerometer K2, at the truth 0: d|a|/dK2_i = -(M^T n)_i
// u_i^2), as the fit estimates them.
Eigen::VectorXd crlb_sigma(const sc::sim::SimResult &sim, const sc::sim::Config &cfg,
                           bool k2 = false) {
  const sc_params_t &t = sim.truth;
  Eigen::Matrix3d M, Minv;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M(i, j) = t.acc.m[i][j];
  Minv = M.inverse();
  Eigen::Vector3d var;
  for (int i = 0; i < 3; ++i)
    var[i] = cfg.noise.acc.white[i] * cfg.noise.acc.white[i] * cfg.rate_hz +
             t.acc.lsb_weight * t.acc.lsb_weight / 12.0;
  const int L[6][2] = {{0, 0}, {1, 0}, {1, 1}, {2, 0}, {2, 1}, {2, 2}};
  const int np = k2 ? 12 : 9;
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(np, np);
  for (std::size_t ri : sim.rest_intervals) {
    const auto &iv = sim.intervals[ri];
    const Eigen::Vector3d f(iv.f_body_mps2[0], iv.f_body_mps2[1], iv.f_body_mps2[2]);
    const Eigen::Vector3d nh = f.normalized();
    const Eigen::Vector3d u = Minv * f;  // scale terms are zero at dT = 0 (constant 25 degC)
    const Eigen::Vector3d db = -(M.transpose() * nh);
    Eigen::VectorXd j(np);
    for (int i = 0; i < 3; ++i) j[i] = db[i];
    for (int e = 0; e < 6; ++e) j[3 + e] = nh[L[e][0]] * u[L[e][1]];
    if (k2)
      for (int i = 0; i < 3; ++i) j[9 + i] = db[i] * u[i] * u[i];
    const double s2 = db.cwiseAbs2().dot(var);
    F += (static_cast<double>(iv.end - iv.begin) / s2) * j * j.transpose();
  }
  return F.inverse().diagonal().cwiseSqrt();
}

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

}  // namespace

int main(int argc, char **argv) {
  const bool speed_only = argc > 1 && std::string(argv[1]) == "--speed";
  // ---- honesty of the uncertainties
  if (!speed_only) {
    Acc all;
    std::map<std::string, Acc> groups;
    zscores(sc::sim::default_plan(), 50, 1000, all, groups);
    zscores(sc::sim::thermal_plan(), 10, 2000, all, groups);
    for (const auto &[g, a] : groups)
      std::printf("# %-28s n %5d mean z %7.3f rms z %7.3f\n", g.c_str(), a.n, a.mean(), a.rms());
    std::printf("BENCH fit_z_rms %.3f\n", all.rms());
    {
      Acc lin;
      std::map<std::string, Acc> lg;
      zscores(sc::sim::default_plan(), 50, 1000, lin, lg, true);
      zscores(sc::sim::thermal_plan(), 10, 2000, lin, lg, true);
      std::printf("BENCH fit_z_rms_no_k2_g2 %.3f\n", lin.rms());
    }

    // ---- efficiency against the CRLB (accelerometer, white noise, default poses)
    // With K2 estimated (the default) against the CRLB of the 12-term model; without it (the
    // model before K2, --no-k2) against the 9-term one; and the cost of K2 on these 9 terms.
    Acc cr, cr9, cost;
    const char *names[9] = {"acc.bias.x.c0", "acc.bias.y.c0", "acc.bias.z.c0",
                            "acc.m.0.0",     "acc.m.1.0",     "acc.m.1.1",
                            "acc.m.2.0",     "acc.m.2.1",     "acc.m.2.2"};
    for (int k = 0; k < 50; ++k) {
      const std::uint64_t seed = 3000 + static_cast<std::uint64_t>(k);
      const auto cfg = config(seed, 100, true);
      const auto sim =
          sc::sim::simulate(sc::sim::random_unit(seed, cfg.sensor), sc::sim::default_plan(), cfg);
      auto o = options(sim);
      const auto fr = sc::fit::fit_session(sim.session, o);
      o.fit_acc_k2 = false;
      const auto f9 = sc::fit::fit_session(sim.session, o);
      bool k2 = false;
      for (const auto &e : fr.entries)
        if (e.id.kind == sc::fit::ParamId::Kind::AccK2 && e.fitted) k2 = true;
      const Eigen::VectorXd sc = crlb_sigma(sim, cfg, k2), s9 = crlb_sigma(sim, cfg);
      for (int p = 0; p < 9; ++p) {
        for (const auto &e : fr.entries)
          if (e.name == names[p]) cr.add((e.value - e.id.in(sim.truth)) / sc[p]);
        for (const auto &e : f9.entries)
          if (e.name == names[p]) cr9.add((e.value - e.id.in(sim.truth)) / s9[p]);
      }
      for (int p = 0; p < 9; ++p) cost.add(sc[p] / s9[p]);
    }
    std::printf("BENCH fit_crlb_ratio_acc %.3f\n", cr.rms());
    std::printf("BENCH fit_crlb_ratio_acc_no_k2 %.3f\n", cr9.rms());
    std::printf("BENCH fit_k2_crlb_cost_acc %.3f\n", cost.rms());
  }

  // ---- speed: 1-hour 1 kHz thermal session
  {
    const auto cfg = config(4242, 1000, false);
    const auto sim =
        sc::sim::simulate(sc::sim::random_unit(4242, cfg.sensor), sc::sim::thermal_plan(), cfg);
    std::printf("# simulated: peak %.1f MB\n", peak_rss_mb());
    const auto t0 = std::chrono::steady_clock::now();
    auto opt = options(sim);
    const std::clock_t c0 = std::clock();
    opt.progress = [t0](double, const char *stage) {
      // Peak RSS so far at each stage start: which stage raises the process's peak.
      std::printf("# %8.3f s  peak %6.1f MB  %s\n",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                  peak_rss_mb(), stage);
    };
    const auto fr = sc::fit::fit_session(sim.session, opt);
    const double cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("# thermal 1 kHz: %zu poses, %zu motions, orders acc %d/%d gyr %d/%d\n",
                fr.poses.size(), fr.motions.size(), fr.acc_bias_order, fr.acc_scale_order,
                fr.gyr_bias_order, fr.gyr_scale_order);
    std::printf("BENCH fit_seconds %.3f s\n", s);
    std::printf("BENCH fit_cpu_seconds %.3f s\n", cpu_s);
    std::printf("BENCH fit_samples %zu\n", sim.session.samples.size());
    std::printf("BENCH fit_peak_rss_mb %.1f MB\n", peak_rss_mb());
  }
  return 0;
}
