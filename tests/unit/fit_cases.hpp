// Fit cases for the validation tests and the sweep benchmark: simulate a unit's calibration
// session with some plan and options, fit it as a user would (latitude given, wrong or absent,
// orders auto or forced), and check the result on a SECOND session of the same unit (the
// default plan at 25 degC, other noise), as `strapcal check` does: before (nominal weights
// only) and after (the fitted model).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "fit/detect.hpp"
#include "fit/evaluate.hpp"
#include "fit/fit.hpp"
#include "io/error.hpp"
#include "sim/sim.hpp"

namespace sc::test {

struct FitCase {
  std::string plan = "default";  // "default" or "thermal"
  std::vector<double> plateaus;  // thermal: plateau temperatures (empty: the plan's default)
  double self_heat_degc = 0;     // warm-up during the session
  int temp_order = -1;           // -1 auto
  bool has_lat = true;
  double lat_error_deg = 0;  // the latitude the user gives is off by this much
  std::uint64_t seed = 1;
  int cut_poses = 0;  // > 0: the session ends after its first cut_poses rests (initial included)
  std::string label() const {
    std::string s = plan;
    if (cut_poses > 0) s += " first " + std::to_string(cut_poses) + " poses";
    if (!plateaus.empty()) {
      s += " plateaus";
      for (double p : plateaus) s += " " + std::to_string(static_cast<int>(p));
    }
    if (self_heat_degc > 0) s += " self-heat " + std::to_string(self_heat_degc);
    if (temp_order >= 0) s += " --temp-order " + std::to_string(temp_order);
    if (!has_lat) s += " no --lat";
    if (lat_error_deg != 0) s += " lat off " + std::to_string(lat_error_deg);
    return s + " seed " + std::to_string(seed);
  }
};

struct Figures {
  double g_rms_mps2 = 0, dir_rms_deg = 0, rest_rms_dph = 0;
};

struct CaseResult {
  bool refused = false;
  std::string error;
  sc::fit::FitResult fit;
  sc_params_t truth{};
  Figures before, after;  // on the second session
  bool worse() const {
    return !refused &&
           (after.g_rms_mps2 > before.g_rms_mps2 || after.dir_rms_deg > before.dir_rms_deg ||
            after.rest_rms_dph > before.rest_rms_dph);
  }
};

inline constexpr double kLat = 45.0;

inline sc::sim::Config case_config(std::uint64_t seed) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = seed;
  cfg.lat_deg = kLat;
  return cfg;
}

inline Figures figures(const sc::fit::Evaluation &e) {
  return {e.g_rms_mps2, e.dir_rms_deg, e.rest_rate_rms_rad_s * 180.0 / M_PI * 3600.0};
}

inline CaseResult run_case(const FitCase &c, bool force = false) {
  CaseResult out;
  sc::sim::Plan plan =
      c.plan == "thermal"
          ? (c.plateaus.empty() ? sc::sim::thermal_plan() : sc::sim::thermal_plan(c.plateaus))
          : sc::sim::default_plan();
  plan.self_heat_degc = c.self_heat_degc;
  if (c.cut_poses > 0) {
    int rests = 0;
    std::size_t k = 0;
    while (k < plan.segments.size() && rests < c.cut_poses)
      rests += plan.segments[k++].kind == sc::sim::Segment::Kind::Rest ? 1 : 0;
    plan.segments.resize(k);
  }
  const sc::sim::Config cfg = case_config(c.seed);
  out.truth = sc::sim::random_unit(c.seed, cfg.sensor);
  const auto a = sc::sim::simulate(out.truth, plan, cfg);
  sc::sim::Config cfg_b = case_config(c.seed + 100000);
  const auto b = sc::sim::simulate(out.truth, sc::sim::default_plan(), cfg_b);
  sc::fit::FitOptions o;
  o.has_lat = c.has_lat;
  o.lat_deg = kLat + c.lat_error_deg;
  o.g_mps2 = a.g_mps2;
  o.acc_lsb_mps2 = out.truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = out.truth.gyr.lsb_weight;
  o.temp_order = c.temp_order;
  o.force = force;
  try {
    out.fit = sc::fit::fit_session(a.session, o);
  } catch (const sc::Error &e) {
    out.refused = true;
    out.error = e.what();
    return out;
  }
  const sc::fit::Detection det = sc::fit::detect_static(b.session);
  const sc_params_t after = sc::fit::params_for_session(out.fit.params, b.session);
  sc_params_t before;
  sc_params_identity(&before, after.acc.lsb_weight, after.gyr.lsb_weight);
  before.t_ref_degc = after.t_ref_degc;
  before.t_min_degc = -1e9;
  before.t_max_degc = 1e9;
  out.before = figures(sc::fit::evaluate(b.session, det, before, b.g_mps2));
  out.after = figures(sc::fit::evaluate(b.session, det, after, b.g_mps2));
  return out;
}

}  // namespace sc::test
