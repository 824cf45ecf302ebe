// Benchmark of the accelerometer K2 estimate (fit/stage_acc_k2.cpp, docs/fit.md "Accelerometer
// K2") on the simulator, over seeds (each its own unit, K2 drawn 0.1..1 mg/g^2 per axis):
//   fit_z_rms_k2             (estimate - truth) / sigma, rms over seeds x axes (target 0.7..1.4)
//   fit_k2_err_rms_mg_g2     rms of estimate - truth, mg/g^2
//   fit_k2_sigma_mean_mg_g2  mean of the sigmas, mg/g^2
//   fit_k2_check_g_rms_with_mps2 / _without_mps2   gravity-magnitude rms on a second session of
//                            the same unit with the calibration, and with its K2 zeroed
//   fit_k2_zero_installed    units without K2 (the default demo unit's class) on which the
//                            held-out gate still installed K2 (of kSeeds)
//   fit_k2_zero_check_g_rms_mps2 / _nok2_mps2   gravity-magnitude rms on a second session of
//                            those units with the calibration, and with one fitted with --no-k2
//   fit_z_rms_gsens2         the same for G2 on units with a large G2 (+-300 (deg/h)/g^2 per
//                            term), over the fitted terms (target 0.7..1.4)
#include <cmath>
#include <cstdio>

#include "fit/evaluate.hpp"
#include "fit_k2_cases.hpp"

int main() {
  constexpr int kSeeds = 24;
  constexpr double kMg = 1e-3 / SC_STANDARD_GRAVITY_MPS2;
  double z2 = 0, e2 = 0, ss = 0, gw = 0, go = 0;
  int n = 0, held = 0;
  for (int s = 1; s <= kSeeds; ++s) {
    const auto seed = static_cast<std::uint64_t>(s) + 300;
    const auto c = sc::test::k2_case(seed);
    const auto z = sc::test::k2_z(c);
    if (z.size() != 3) ++held;
    for (const auto &e : c.fit.entries)
      if (e.id.kind == sc::fit::ParamId::Kind::AccK2 && e.fitted) {
        const double d = e.value - c.sim.truth.acc_k2_s2_per_m[e.id.i];
        z2 += d * d / (e.sigma * e.sigma);
        e2 += d * d;
        ss += e.sigma;
        ++n;
      }
    sc::sim::Config cfg2;
    cfg2.seed = seed + 5000;
    const auto second = sc::sim::simulate(c.sim.truth, sc::sim::default_plan(), cfg2);
    sc::fit::DetectOptions d;
    d.require_initial_rest = false;
    const auto det = sc::fit::detect_static(second.session, d);
    const sc_params_t with = sc::fit::params_for_session(c.fit.params, second.session);
    sc_params_t without = with;
    for (int i = 0; i < 3; ++i) without.acc_k2_s2_per_m[i] = 0;
    gw += sc::fit::evaluate(second.session, det, with, second.g_mps2).g_rms_mps2 / kSeeds;
    go += sc::fit::evaluate(second.session, det, without, second.g_mps2).g_rms_mps2 / kSeeds;
  }
  if (n == 0) {
    std::printf("bench_k2: K2 was never fitted\n");
    return 1;
  }
  std::printf("BENCH fit_z_rms_k2 %.3f\n", std::sqrt(z2 / n));
  std::printf("BENCH fit_k2_err_rms_mg_g2 %.4f mg/g^2\n", std::sqrt(e2 / n) / kMg);
  std::printf("BENCH fit_k2_sigma_mean_mg_g2 %.4f mg/g^2\n", ss / n / kMg);
  std::printf("BENCH fit_k2_held_units %d\n", held);
  std::printf("BENCH fit_k2_check_g_rms_with_mps2 %.3g m/s^2\n", gw);
  std::printf("BENCH fit_k2_check_g_rms_without_mps2 %.3g m/s^2\n", go);

  // Units without K2: the gate must leave it out, or install it only where it does no harm.
  {
    sc::sim::NonlinearTruth none;
    none.acc_k2_mg_per_g2 = 0;
    int installed = 0;
    double g_gate = 0, g_nok2 = 0;
    for (int s = 1; s <= kSeeds; ++s) {
      const auto seed = static_cast<std::uint64_t>(s) + 500;
      const auto c = sc::test::k2_case(seed, none);
      if (!sc::test::k2_z(c).empty()) ++installed;
      auto o = sc::test::k2_fit_options(c.sim, sc::sim::Config{}.lat_deg);
      o.fit_acc_k2 = false;
      const auto nok2 = sc::fit::fit_session(c.sim.session, o);
      sc::sim::Config cfg2;
      cfg2.seed = seed + 5000;
      const auto second = sc::sim::simulate(c.sim.truth, sc::sim::default_plan(), cfg2);
      sc::fit::DetectOptions d;
      d.require_initial_rest = false;
      const auto det = sc::fit::detect_static(second.session, d);
      const auto g_of = [&](const sc_params_t &p) {
        return sc::fit::evaluate(second.session, det,
                                 sc::fit::params_for_session(p, second.session), second.g_mps2)
            .g_rms_mps2;
      };
      g_gate += g_of(c.fit.params) / kSeeds;
      g_nok2 += g_of(nok2.params) / kSeeds;
    }
    std::printf("BENCH fit_k2_zero_installed %d\n", installed);
    std::printf("BENCH fit_k2_zero_check_g_rms_mps2 %.4g m/s^2\n", g_gate);
    std::printf("BENCH fit_k2_zero_check_g_rms_nok2_mps2 %.4g m/s^2\n", g_nok2);
  }

  // G2: units with every term uniform in +-300 (deg/h)/g^2 (a large quadratic g-sensitivity,
  // which the BIC supports on the default plan); the fitted terms' normalised errors.
  sc::sim::NonlinearTruth g2t;
  g2t.gyr_g2_dph_per_g2 = 300;
  double gz2 = 0;
  int gn = 0, g_held = 0;
  for (int s = 1; s <= kSeeds; ++s) {
    const auto c = sc::test::k2_case(static_cast<std::uint64_t>(s) + 400, g2t);
    bool fitted = false;
    for (const auto &e : c.fit.entries)
      if (e.id.kind == sc::fit::ParamId::Kind::GSens2 && e.fitted) {
        const double d = e.value - sc::test::g2_tracefree(c.sim.truth, e.id.i, e.id.j);
        gz2 += d * d / (e.sigma * e.sigma);
        ++gn;
        fitted = true;
      }
    if (!fitted) ++g_held;
  }
  if (gn > 0) std::printf("BENCH fit_z_rms_gsens2 %.3f\n", std::sqrt(gz2 / gn));
  std::printf("BENCH fit_gsens2_held_units %d\n", g_held);
  return 0;
}
