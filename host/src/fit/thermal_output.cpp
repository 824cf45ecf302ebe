// strapcal host — the thermal fit's summary text and JSON (thermal_output.hpp).
#include "fit/thermal_output.hpp"

#include <cmath>
#include <cstdio>

namespace sc::fit {

namespace {

std::string unit_of(const ThermalAxis &ax, int c) {
  if (ax.weight > 0) return c < 3 ? "m/s^2" : "rad/s";
  return "file units";
}

const char *legs_name(ThermalLegs l) {
  return l == ThermalLegs::Both ? "both" : l == ThermalLegs::Heating ? "heating" : "cooling";
}

double phys(const ThermalAxis &ax) { return ax.weight > 0 ? ax.weight : 1.0; }

}  // namespace

std::vector<std::string> thermal_warnings(const ThermalFit &f) {
  std::vector<std::string> out = f.warnings;
  char b[512];
  for (int c = 0; c < 6; ++c) {
    const ThermalAxis &ax = f.axis[c];
    const double w = phys(ax);
    const char *u = ax.weight > 0 ? (c < 3 ? "m/s^2" : "rad/s") : "file units";
    const double fl = ax.heldout_floor[ax.order];
    const double ratio = fl > 0 ? ax.heldout_rms[ax.order] / fl : 0;
    if (ratio > kThermalHeldoutWarnRatio) {
      std::snprintf(b, sizeof b,
                    "%s: the order-%d curve predicts held-out temperatures %.2f times worse than "
                    "the noise floor (held-out rms %.3g %s): the bias does not follow a "
                    "polynomial the firmware can apply; expect that residual",
                    ax.name.c_str(), ax.order, ratio, ax.heldout_rms[ax.order] * w, u);
      out.push_back(b);
    }
    if (ax.legs_compared && std::abs(ax.leg_diff) > 3.0 * ax.leg_diff_sigma) {
      std::snprintf(b, sizeof b,
                    "%s: heating and cooling legs differ by %.3g +- %.2g %s (hysteresis, %.1f "
                    "sigma); the single curve leaves %.3g on heating and %.3g on cooling",
                    ax.name.c_str(), ax.leg_diff * w, ax.leg_diff_sigma * w, u,
                    std::abs(ax.leg_diff) / ax.leg_diff_sigma, ax.single_err_heating * w,
                    ax.single_err_cooling * w);
      out.push_back(b);
    }
  }
  return out;
}

std::string thermal_summary(const ThermalFit &f) {
  std::string o;
  char b[512];
  std::snprintf(b, sizeof b, "thermal ramps: %zu, T_ref %.2f degC, range %.2f..%.2f degC\n",
                f.ramps.size(), f.t_ref_degc, f.t_min_degc, f.t_max_degc);
  o += b;
  for (const ThermalRamp &r : f.ramps) {
    std::snprintf(b, sizeof b,
                  "  %s: %zu samples (%zu rejected), %.0f s at %.3g Hz, %.1f degC first, "
                  "%.1f..%.1f degC; gravity along (%.3f, %.3f, %.3f), tilt spread %.2f deg\n",
                  r.source.c_str(), r.n_samples, r.n_rejected, r.duration_s, r.rate_hz,
                  r.temp_first_degc, r.temp_min_degc, r.temp_max_degc, r.gravity_dir[0],
                  r.gravity_dir[1], r.gravity_dir[2], r.tilt_spread_deg);
    o += b;
  }
  o += "  " + f.temp.summary + "\n";
  if (f.temp.lag_applied)
    std::snprintf(b, sizeof b,
                  "  lag of the bias behind the reading: %.1f +- %.1f s, applied (held-out error "
                  "%.0f %% lower)\n",
                  f.temp.lag_s, f.temp.lag_sigma_s, 100.0 * f.temp.lag_heldout_gain);
  else if (f.temp.lag_s > 0)
    std::snprintf(b, sizeof b,
                  "  lag: not supported (the best, %.1f s, changes the held-out error by %.1f "
                  "%% and -2 log L by %.1f; applied when both fall by more than 5 %% and "
                  "%.0f)\n",
                  f.temp.lag_s, -100.0 * f.temp.lag_heldout_gain, -f.temp.lag_log_lr, kLagMinLogLr);
  else
    std::snprintf(b, sizeof b, "  lag: none found\n");
  o += b;
  int nh = 0, nc = 0;
  for (const ThermalLeg &l : f.leg_list) (l.heating ? nh : nc)++;
  std::snprintf(b, sizeof b,
                "  legs: %d heating, %d cooling; fitted: %s; %zu observations, %.0f effective "
                "samples (every %.2g degC bin weighted equally)\n",
                nh, nc, legs_name(f.legs), f.n_obs, f.effective_samples, 1.0);
  o += b;
  std::snprintf(b, sizeof b, "  order (held-out temperature bins): acc %d, gyr %d\n", f.acc_order,
                f.gyr_order);
  o += b;
  o += "  axis    held-out rms / floor, order 0 1 2 3     change at T_min, T_max (1-sigma)"
       "        heating - cooling\n";
  for (int c = 0; c < 6; ++c) {
    const ThermalAxis &ax = f.axis[c];
    const double w = phys(ax);
    std::string ho;
    for (int k = 0; k <= 3; ++k) {
      std::snprintf(b, sizeof b, "%s%5.2f", k ? " " : "",
                    ax.heldout_floor[k] > 0 ? ax.heldout_rms[k] / ax.heldout_floor[k] : 0.0);
      ho += b;
    }
    std::string legs = "-";
    if (ax.legs_compared) {
      std::snprintf(b, sizeof b, "%+.4g +- %.2g", ax.leg_diff * w, ax.leg_diff_sigma * w);
      legs = b;
    }
    std::snprintf(
        b, sizeof b, "  %s   %s   %+.4g (%.2g), %+.4g (%.2g) %s   %s\n", ax.name.c_str(),
        ho.c_str(), ax.change(f.t_min_degc, f.t_ref_degc) * w,
        ax.change_sigma(f.t_min_degc, f.t_ref_degc) * w, ax.change(f.t_max_degc, f.t_ref_degc) * w,
        ax.change_sigma(f.t_max_degc, f.t_ref_degc) * w, unit_of(ax, c).c_str(), legs.c_str());
    o += b;
  }
  o += "  not given by a ramp:\n";
  for (const std::string &s : f.cannot) o += "    - " + s + "\n";
  for (const std::string &s : thermal_warnings(f)) o += "  warning: " + s + "\n";
  return o;
}

nlohmann::json thermal_json(const ThermalFit &f) {
  using nlohmann::json;
  json j;
  j["schema"] = "strapcal-thermal/1";
  j["t_ref_degc"] = f.t_ref_degc;
  j["t_min_degc"] = f.t_min_degc;
  j["t_max_degc"] = f.t_max_degc;
  j["acc_order"] = f.acc_order;
  j["gyr_order"] = f.gyr_order;
  j["legs_fitted"] = legs_name(f.legs);
  j["observations"] = f.n_obs;
  j["effective_samples"] = f.effective_samples;
  j["temperature_sensor"] = {{"resolution_degc", f.temp.resolution_degc},
                             {"quantised", f.temp.quantised},
                             {"update_s", f.temp.update_s},
                             {"held", f.temp.held},
                             {"reconstructed", f.temp.reconstructed},
                             {"lag_s", f.temp.lag_s},
                             {"lag_sigma_s", f.temp.lag_sigma_s},
                             {"lag_applied", f.temp.lag_applied},
                             {"lag_heldout_gain", f.temp.lag_heldout_gain},
                             {"lag_minus2_log_likelihood_drop", f.temp.lag_log_lr}};
  json ramps = json::array();
  for (const ThermalRamp &r : f.ramps)
    ramps.push_back({{"source", r.source},
                     {"samples", r.n_samples},
                     {"rejected", r.n_rejected},
                     {"duration_s", r.duration_s},
                     {"rate_hz", r.rate_hz},
                     {"temp_first_degc", r.temp_first_degc},
                     {"temp_min_degc", r.temp_min_degc},
                     {"temp_max_degc", r.temp_max_degc},
                     {"gravity_dir", {r.gravity_dir[0], r.gravity_dir[1], r.gravity_dir[2]}},
                     {"tilt_spread_deg", r.tilt_spread_deg}});
  j["ramps"] = ramps;
  json legs = json::array();
  for (const ThermalLeg &l : f.leg_list)
    legs.push_back({{"ramp", l.ramp},
                    {"heating", l.heating},
                    {"t_begin_s", l.t_begin_s},
                    {"t_end_s", l.t_end_s},
                    {"temp_from_degc", l.temp_from_degc},
                    {"temp_to_degc", l.temp_to_degc}});
  j["legs"] = legs;
  json axes = json::array();
  for (int c = 0; c < 6; ++c) {
    const ThermalAxis &ax = f.axis[c];
    const double w = phys(ax);
    json a = {{"name", ax.name}, {"unit", unit_of(ax, c)}, {"order", ax.order}};
    json coef = json::array(), sig = json::array(), ho = json::array();
    for (int k = 1; k <= 3; ++k) {
      coef.push_back(ax.coef[k] * w);
      sig.push_back(k <= ax.order ? std::sqrt(ax.cov[k][k]) * w : 0.0);
    }
    for (int k = 0; k <= 3; ++k)
      ho.push_back(
          {{"order", k},
           {"rms", ax.heldout_rms[k] * w},
           {"floor", ax.heldout_floor[k] * w},
           {"ratio", ax.heldout_floor[k] > 0 ? ax.heldout_rms[k] / ax.heldout_floor[k] : 0.0}});
    a["coef_c1_c3"] = coef;
    a["sigma_c1_c3"] = sig;
    a["heldout"] = ho;
    a["noise"] = {{"white_per_sample", ax.white_sigma * w},
                  {"floor_per_run", ax.floor_sigma * w},
                  {"random_walk_per_rts", ax.rw_k * w}};
    a["residual_rms"] = ax.resid_rms * w;
    if (ax.legs_compared)
      a["legs"] = {{"heating_minus_cooling", ax.leg_diff * w},
                   {"sigma", ax.leg_diff_sigma * w},
                   {"max_abs", ax.leg_diff_max * w},
                   {"overlap_degc", {ax.overlap_lo_degc, ax.overlap_hi_degc}},
                   {"single_curve_error_heating", ax.single_err_heating * w},
                   {"single_curve_error_cooling", ax.single_err_cooling * w}};
    axes.push_back(a);
  }
  j["axes"] = axes;
  j["cannot_determine"] = f.cannot;
  j["warnings"] = thermal_warnings(f);
  return j;
}

std::vector<report::ThermalRampAxis> thermal_report(const ThermalFit &f) {
  std::vector<report::ThermalRampAxis> out;
  for (int c = 0; c < 6; ++c) {
    const ThermalAxis &ax = f.axis[c];
    const double w = phys(ax);
    report::ThermalRampAxis a;
    a.title = ax.name;
    a.unit = unit_of(ax, c);
    a.t_ref_degc = f.t_ref_degc;
    a.t_min_degc = f.t_min_degc;
    a.t_max_degc = f.t_max_degc;
    a.coeffs = {0, ax.coef[1] * w, ax.coef[2] * w, ax.coef[3] * w};
    for (const ThermalPoint &p : f.points) {
      if (p.axis != c) continue;
      // Each point has its ramp's constant removed: it lies on the curve, which is 0 at T_ref.
      (p.heating ? a.heat_temp_degc : a.cool_temp_degc).push_back(p.temp_degc);
      (p.heating ? a.heat_value : a.cool_value).push_back(p.value * w);
      a.heldout_temp_degc.push_back(p.temp_degc);
      a.heldout_resid.push_back(p.heldout * w);
    }
    char b[256];
    const double fl = ax.heldout_floor[ax.order];
    std::snprintf(b, sizeof b, "Order %d; held-out rms %.3g %s, %.2f times the noise floor.",
                  ax.order, ax.heldout_rms[ax.order] * w, a.unit.c_str(),
                  fl > 0 ? ax.heldout_rms[ax.order] / fl : 0.0);
    a.caption = b;
    if (ax.legs_compared) {
      std::snprintf(b, sizeof b, " Heating minus cooling %.3g +- %.2g %s.", ax.leg_diff * w,
                    ax.leg_diff_sigma * w, a.unit.c_str());
      a.caption += b;
    }
    out.push_back(a);
  }
  return out;
}

}  // namespace sc::fit
