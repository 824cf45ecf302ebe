// The fit on the real recordings and on the simulator's handheld plan. Prints:
//   BENCH real_sessions_total <N>     multi-position sessions in tests/data/real/
//   BENCH real_sessions_fitted <N>    of them fitted by the default `fit` (no --lat, orders auto)
//   BENCH fit_seconds_handheld <x>    fit_session() wall time on a simulated handheld session
// and one '#' line per session with its figures, among them the fit's direction figure and an
// independent scoring of the same calibration (fit::evaluate, the reference compensation) on
// the detected rests each shrunk by 0.5 s at both ends -- a deliberately conservative rule: only
// the middle of each rest, so a boundary drawn inside a motion cannot flatter or spoil it.
#include <chrono>
#include <vector>
#include <cmath>
#include <cstdio>

#include "fit/detect.hpp"
#include "fit/evaluate.hpp"
#include "fit/fit.hpp"
#include "io/error.hpp"
#include "real_sessions.hpp"
#include "sim/sim.hpp"

namespace {

double rms_g(const sc::fit::FitResult &r) {
  double s = 0;
  for (const auto &p : r.poses) s += p.g_err_after_mps2 * p.g_err_after_mps2;
  return r.poses.empty() ? 0 : std::sqrt(s / static_cast<double>(r.poses.size()));
}
double rms_dir(const sc::fit::FitResult &r) {
  double s = 0;
  int n = 0;
  for (const auto &m : r.motions)
    if (m.used) {
      s += m.dir_err_after_deg * m.dir_err_after_deg;
      ++n;
    }
  return n ? std::sqrt(s / n) : 0;
}

// Direction rms of the calibration on the detected rests shrunk by 0.5 s at both ends.
double conservative_dir(const sc::Session &s, const sc_params_t &p) {
  sc::fit::DetectOptions o;
  o.require_initial_rest = false;
  sc::fit::Detection d = sc::fit::detect_static(s, o);
  const auto cut = static_cast<std::size_t>(std::lround(0.5 * d.rate_hz));
  std::vector<sc::fit::Interval> kept;
  for (const auto &iv : d.statics)
    if (iv.last - iv.first > 3 * cut) kept.push_back({iv.first + cut, iv.last - cut});
  d.statics = kept;
  return sc::fit::evaluate(s, d, sc::fit::params_for_session(p, s), 9.81).dir_rms_deg;
}

}  // namespace

int main() {
  const auto sessions = sc::test::real_multiposition_sessions();
  int fitted = 0;
  for (const auto &rs : sessions) {
    try {
      const sc::Session s = sc::test::load_real(rs);
      const auto r = sc::fit::fit_session(s, sc::fit::FitOptions{});
      ++fitted;
      std::printf(
          "# %-50s %s, %zu poses, |a|-g rms %.4g m/s^2, direction rms %.3g deg (scored on "
          "the rests' middles: %.3g deg), rest rate %.4g deg/h\n",
          rs.file.c_str(), sc::fit::method_name(r.method), r.poses.size(), rms_g(r), rms_dir(r),
          conservative_dir(s, r.params), r.rest_rate_rms_rad_s * 180 / M_PI * 3600);
    } catch (const sc::Error &e) {
      std::printf("# %-50s refused: %s\n", rs.file.c_str(), e.what());
    }
  }
  std::printf("BENCH real_sessions_total %zu\n", sessions.size());
  std::printf("BENCH real_sessions_fitted %d\n", fitted);
  sc::sim::Config cfg;
  cfg.seed = 5;
  const sc_params_t truth = sc::sim::random_unit(5, cfg.sensor);
  const auto sim = sc::sim::simulate(truth, sc::sim::named_plan("handheld"), cfg);
  sc::fit::FitOptions o;
  o.acc_lsb_mps2 = truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = truth.gyr.lsb_weight;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    (void)sc::fit::fit_session(sim.session, o);
    std::printf("BENCH fit_seconds_handheld %.3f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  } catch (const sc::Error &e) {
    std::printf("# handheld refused: %s\n", e.what());
  }
  return 0;
}
