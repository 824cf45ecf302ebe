// strapcal host — the fit's printed summary, JSON sections and report input (fit_output.hpp).
#include "io/constants.hpp"
#include "fit/fit_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <vector>

namespace sc::fit {

namespace {

using nlohmann::json;

constexpr double kDegPerHourPerRadS = 180.0 / kPi * 3600.0;

// printf onto a string.
void put(std::string &out, const char *f, ...) __attribute__((format(printf, 2, 3)));
void put(std::string &out, const char *f, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, f);
  const int n = std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  if (n < 0) return;
  if (static_cast<std::size_t>(n) < sizeof buf) {
    out += buf;
    return;
  }
  std::vector<char> big(static_cast<std::size_t>(n) + 1);
  va_start(ap, f);
  std::vsnprintf(big.data(), big.size(), f, ap);
  va_end(ap);
  out += big.data();
}

double rms(const std::vector<double> &v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? 0 : std::sqrt(s / static_cast<double>(v.size()));
}
double maxabs(const std::vector<double> &v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}
double rms3(const double v[3]) { return std::sqrt((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / 3); }

json sigma_or_null(const FitResult &r, const std::string &name) {
  for (const auto &e : r.entries)
    if (e.name == name) return e.fitted ? json(e.sigma) : json(nullptr);
  return json(nullptr);
}

}  // namespace

ResidualFigures residual_figures(const FitResult &r) {
  std::vector<double> gb, ga, db, da;
  for (const auto &p : r.poses) {
    gb.push_back(p.g_err_before_mps2);
    ga.push_back(p.g_err_after_mps2);
  }
  for (const auto &m : r.motions)
    if (m.used) {
      db.push_back(m.dir_err_before_deg);
      da.push_back(m.dir_err_after_deg);
    }
  ResidualFigures f;
  f.g_rms_before_mps2 = rms(gb);
  f.g_rms_after_mps2 = rms(ga);
  f.g_max_after_mps2 = maxabs(ga);
  f.dir_rms_before_deg = rms(db);
  f.dir_rms_after_deg = rms(da);
  f.dir_max_after_deg = maxabs(da);
  f.motions_used = da.size();
  return f;
}

std::string summary_text(const FitResult &r, const std::string &source) {
  std::string o;
  const ResidualFigures f = residual_figures(r);
  put(o, "session %s: %zu samples at %.1f Hz, temperature %.2f..%.2f degC\n", source.c_str(),
      r.n_samples, r.rate_hz, r.session_t_min_degc, r.session_t_max_degc);
  put(o, "method: %s\n",
      r.method == FitMethod::Faces ? "six-face protocol (--method faces)"
      : r.method == FitMethod::RateTable
          ? "rate table, from the known rates (the session's table log)"
          : "scalar, multi-position (--method scalar)");
  put(o,
      "static detection: window %.3f s, threshold %.2f x the initial rest's variance "
      "(acc noise %.3g m/s^2, gyro noise %.3g rad/s per sample, rms of axes)\n",
      r.window_s, r.threshold_factor, rms3(r.acc_noise_mps2), rms3(r.gyr_noise_rad_s));
  put(o, "  %zu static poses, %zu motions (%zu used); gravity %.6f m/s^2\n", r.poses.size(),
      r.motions.size(), f.motions_used, r.g_mps2);
  put(o, "temperature orders: acc bias %d scale %d, gyro bias %d scale %d\n", r.acc_bias_order,
      r.acc_scale_order, r.gyr_bias_order, r.gyr_scale_order);
  for (const auto &st : r.stages)
    put(o,
        "stage %-18s residuals %5zu params %3zu chi2/dof %.3f condition %.3g rank %d\n"
        "  optimiser: %s\n",
        st.name.c_str(), st.n_residuals, st.n_params, st.chi2_dof, st.condition, st.rank,
        st.optimiser.c_str());
  put(o, "\npose  t_start_s  temp_degc  |a|-g before m/s^2  after m/s^2\n");
  for (std::size_t k = 0; k < r.poses.size(); ++k)
    put(o, "%4zu %10.2f %10.2f %19.6f %12.6f\n", k, r.poses[k].t_start_s, r.poses[k].temp_degc,
        r.poses[k].g_err_before_mps2, r.poses[k].g_err_after_mps2);
  put(o, "\nmotion from->to  duration_s  direction error before deg  after deg\n");
  for (std::size_t k = 0; k < r.motions.size(); ++k) {
    const auto &m = r.motions[k];
    put(o, "%6zu %4d->%-4d %10.2f %27.4f %10.4f%s\n", k, m.from_pose, m.to_pose, m.duration_s,
        m.dir_err_before_deg, m.dir_err_after_deg, m.used ? "" : "  (excluded: saturated)");
  }
  put(o, "\nparameter                 value            1-sigma     unit\n");
  for (const auto &e : r.entries) {
    if (e.fitted)
      put(o, "%-22s %16.9g %12.3g  %s\n", e.name.c_str(), e.value, e.sigma, e.unit.c_str());
    else
      put(o, "%-22s %16.9g %12s  %s\n", e.name.c_str(), e.value, "held", e.unit.c_str());
  }
  for (const auto &w : r.warnings) put(o, "warning: %s\n", w.c_str());
  return o;
}

std::string figures_text(const FitResult &r) {
  std::string o;
  const ResidualFigures f = residual_figures(r);
  put(o, "gravity magnitude error rms: before %.4g m/s^2, after %.4g m/s^2 (%.0fx)\n",
      f.g_rms_before_mps2, f.g_rms_after_mps2,
      f.g_rms_after_mps2 > 0 ? f.g_rms_before_mps2 / f.g_rms_after_mps2 : 0.0);
  put(o, "gravity direction error rms after motions: before %.4g deg, after %.4g deg (%.0fx)\n",
      f.dir_rms_before_deg, f.dir_rms_after_deg,
      f.dir_rms_after_deg > 0 ? f.dir_rms_before_deg / f.dir_rms_after_deg : 0.0);
  const double dph = kDegPerHourPerRadS;
  put(o,
      "gyro rate at rest after calibration: rms %.4g deg/h, max %.4g deg/h (Earth rate and rest "
      "noise allow %.4g deg/h)\n",
      r.rest_rate_rms_rad_s * dph, r.rest_rate_max_rad_s * dph, r.rest_rate_allowance_rad_s * dph);
  return o;
}

TruthComparison compare_with_truth(const FitResult &r, const sc_params_t &truth) {
  TruthComparison t;
  double s2 = 0;
  int n = 0;
  put(t.text, "\nparameter               error/sigma   (error = fit - truth)\n");
  for (const auto &e : r.entries) {
    if (!e.fitted) continue;
    const double z = (e.value - e.id.in(truth)) / e.sigma;
    s2 += z * z;
    ++n;
    t.z[e.name] = z;
    put(t.text, "%-22s %10.2f\n", e.name.c_str(), z);
  }
  if (n > 0) put(t.text, "rms error/sigma over %d parameters: %.3f\n", n, std::sqrt(s2 / n));
  if (std::abs(truth.t_ref_degc - r.params.t_ref_degc) > 1e-9)
    put(t.text,
        "note: truth T_ref %.2f degC, fit T_ref %.2f degC: temperature terms compare only when "
        "the references agree\n",
        truth.t_ref_degc, r.params.t_ref_degc);
  return t;
}

json uncertainty_json(const FitResult &r) {
  const char *ax[3] = {"x", "y", "z"};
  auto triad = [&](const std::string &pre, const char *unit, bool lower) {
    json j;
    json b = json::array(), m = json::array(), s = json::array();
    for (int i = 0; i < 3; ++i) {
      json bi = json::array(), mi = json::array(), si = json::array();
      for (int k = 0; k < 4; ++k)
        bi.push_back(sigma_or_null(r, pre + ".bias." + ax[i] + ".c" + std::to_string(k)));
      for (int k = 1; k <= 2; ++k)
        si.push_back(sigma_or_null(r, pre + ".scale_tc." + ax[i] + ".s" + std::to_string(k)));
      for (int k = 0; k < 3; ++k)
        mi.push_back(lower && k > i ? json(0.0)
                                    : sigma_or_null(r, pre + ".m." + std::to_string(i) + "." +
                                                           std::to_string(k)));
      b.push_back(bi);
      m.push_back(mi);
      s.push_back(si);
    }
    j[std::string("bias_") + unit] = b;
    j["m"] = m;
    j["scale_tc"] = s;
    return j;
  };
  json u;
  u["note"] =
      "1-sigma, same structure and units as the parameters; null = held at nominal; "
      "upper triangle of the accelerometer M is 0 by the body-frame convention; covariance: "
      "per estimation stage, of its fitted terms (no covariance between stages)";
  json cv = json::array();
  for (const CovarianceBlock &b : r.covariance)
    cv.push_back({{"stage", b.stage}, {"names", b.names}, {"matrix_row_major", b.cov}});
  u["covariance"] = cv;
  u["accelerometer"] = triad("acc", "mps2", true);
  json g = triad("gyr", "rad_s", false);
  json gs = json::array();
  for (int i = 0; i < 3; ++i) {
    json row = json::array();
    for (int j = 0; j < 3; ++j)
      row.push_back(sigma_or_null(r, "gyr.g_sens." + std::to_string(i) + "." + std::to_string(j)));
    gs.push_back(row);
  }
  g["g_sens_rad_s_per_mps2"] = gs;
  u["gyroscope"] = g;
  return u;
}

json fit_section_json(const FitResult &r, double fit_seconds) {
  const ResidualFigures f = residual_figures(r);
  const double dph = kDegPerHourPerRadS;
  json fit;
  fit["method"] = method_name(r.method);
  fit["samples"] = r.n_samples;
  fit["rate_hz"] = r.rate_hz;
  fit["static_window_s"] = r.window_s;
  fit["static_threshold_factor"] = r.threshold_factor;
  fit["poses"] = r.poses.size();
  fit["motions"] = r.motions.size();
  fit["motions_used"] = f.motions_used;
  fit["temperature_order"] = {{"acc_bias", r.acc_bias_order},
                              {"acc_scale", r.acc_scale_order},
                              {"gyr_bias", r.gyr_bias_order},
                              {"gyr_scale", r.gyr_scale_order}};
  json stages = json::array();
  for (const auto &st : r.stages)
    stages.push_back({{"name", st.name},
                      {"residuals", st.n_residuals},
                      {"params", st.n_params},
                      {"chi2", st.chi2},
                      {"chi2_dof", st.chi2_dof},
                      {"condition", st.condition},
                      {"rank", st.rank},
                      {"optimiser", st.optimiser}});
  fit["stages"] = stages;
  fit["residuals"] = {{"gravity_magnitude_rms_before_mps2", f.g_rms_before_mps2},
                      {"gravity_magnitude_rms_after_mps2", f.g_rms_after_mps2},
                      {"gravity_magnitude_max_after_mps2", f.g_max_after_mps2},
                      {"gravity_direction_rms_before_deg", f.dir_rms_before_deg},
                      {"gravity_direction_rms_after_deg", f.dir_rms_after_deg},
                      {"gravity_direction_max_after_deg", f.dir_max_after_deg},
                      {"rest_rate_rms_after_dph", r.rest_rate_rms_rad_s * dph},
                      {"rest_rate_max_after_dph", r.rest_rate_max_rad_s * dph},
                      {"rest_rate_allowance_dph", r.rest_rate_allowance_rad_s * dph}};
  json poses = json::array();
  for (const auto &p : r.poses)
    poses.push_back({p.t_start_s, p.t_end_s, p.temp_degc, p.g_err_after_mps2});
  fit["pose_g_err_mps2"] = {{"columns", {"t_start_s", "t_end_s", "temp_degc", "g_err"}},
                            {"rows", poses}};
  json mots = json::array();
  for (const auto &m : r.motions) mots.push_back({m.from_pose, m.to_pose, m.dir_err_after_deg});
  fit["motion_dir_err_deg"] = {{"columns", {"from", "to", "dir_err"}}, {"rows", mots}};
  fit["seconds"] = fit_seconds;
  return fit;
}

namespace {

// Temperature dependence: the bias polynomials, and the scale-factor polynomials
// (s1 dT + s2 dT^2, in ppm) when any of them was fitted. No per-axis points: a static plateau
// measures |a| - g and the rest rate, not each axis's bias (the caption says so).
std::vector<sc::report::TempDependence> temperature_plots(const FitResult &r) {
  std::vector<sc::report::TempDependence> out;
  bool scale_fitted = false;
  for (const auto &e : r.entries)
    scale_fitted = scale_fitted || (e.fitted && e.id.kind == ParamId::Kind::ScaleTc);
  for (int kind = 0; kind < (scale_fitted ? 4 : 2); ++kind) {
    const bool acc = kind % 2 == 0, scale = kind >= 2;
    sc::report::TempDependence td;
    td.title =
        std::string(acc ? "accelerometer" : "gyroscope") + (scale ? " scale factor" : " bias");
    td.unit = scale ? "ppm" : acc ? "m/s^2" : "rad/s";
    td.t_ref_degc = r.params.t_ref_degc;
    td.t_min_degc = r.params.t_min_degc;
    td.t_max_degc = r.params.t_max_degc;
    const sc_triad_params_t &t = acc ? r.params.acc : r.params.gyr;
    const std::vector<TempPoint> &pts = acc ? r.acc_bias_points : r.gyr_bias_points;
    if (!scale)
      td.points_note = acc ? "points: the bias each 1 degC bin of the rests needs to agree with "
                             "gravity, the rest of the model held at the fit"
                           : "points: the mean rate at rest in each 1 degC bin minus the "
                             "g-sensitivity (Earth rate, at most 0.004 deg/s, included)";
    for (int i = 0; i < 3; ++i) {
      auto &ax = td.axes[static_cast<std::size_t>(i)];
      if (!scale)
        for (const TempPoint &pt : pts) {
          ax.temp_degc.push_back(pt.temp_degc);
          ax.value.push_back(pt.value[i]);
        }
      if (scale)
        ax.coeffs = {0.0, t.scale_tc[i][0] * 1e6, t.scale_tc[i][1] * 1e6};
      else
        ax.coeffs = {t.bias[i][0], t.bias[i][1], t.bias[i][2], t.bias[i][3]};
    }
    out.push_back(td);
  }
  return out;
}

}  // namespace

sc::report::ReportInput report_input(const FitResult &r, const std::string &serial,
                                     const std::string &source) {
  const ResidualFigures f = residual_figures(r);
  const double dph = kDegPerHourPerRadS;
  sc::report::ReportInput ri;
  ri.serial = serial;
  ri.session_source = source;
  ri.summary = {
      {"samples", std::to_string(r.n_samples)},
      {"poses / motions",
       std::to_string(r.poses.size()) + " / " + std::to_string(r.motions.size())},
      {"gravity magnitude rms before / after (m/s^2)",
       std::to_string(f.g_rms_before_mps2) + " / " + std::to_string(f.g_rms_after_mps2)},
      {"gravity direction rms before / after (deg)",
       std::to_string(f.dir_rms_before_deg) + " / " + std::to_string(f.dir_rms_after_deg)},
      {"gyro rate at rest after, rms / max / allowance (deg/h)",
       std::to_string(r.rest_rate_rms_rad_s * dph) + " / " +
           std::to_string(r.rest_rate_max_rad_s * dph) + " / " +
           std::to_string(r.rest_rate_allowance_rad_s * dph)},
      {"static threshold (x rest variance)", std::to_string(r.threshold_factor)}};
  for (const auto &st : r.stages)
    ri.summary.push_back({"stage " + st.name, "chi2/dof " + std::to_string(st.chi2_dof) +
                                                  ", condition " + std::to_string(st.condition) +
                                                  ", " + st.optimiser});
  for (std::size_t k = 0; k < r.poses.size(); ++k) {
    sc::report::StaticPose sp;
    sp.index = static_cast<int>(k);
    sp.t_start_s = r.poses[k].t_start_s;
    sp.t_end_s = r.poses[k].t_end_s;
    sp.temp_degc = r.poses[k].temp_degc;
    sp.g_err_before_mps2 = r.poses[k].g_err_before_mps2;
    sp.g_err_after_mps2 = r.poses[k].g_err_after_mps2;
    ri.poses.push_back(sp);
  }
  for (std::size_t k = 0; k < r.motions.size(); ++k) {
    sc::report::Motion m;
    m.index = static_cast<int>(k);
    m.from_pose = r.motions[k].from_pose;
    m.to_pose = r.motions[k].to_pose;
    m.dir_err_before_deg = r.motions[k].dir_err_before_deg;
    m.dir_err_after_deg = r.motions[k].dir_err_after_deg;
    ri.motions.push_back(m);
  }
  ri.temperature = temperature_plots(r);
  for (const auto &e : r.entries)
    ri.params.push_back({e.name, e.value, e.fitted ? e.sigma : -1.0, e.unit});
  ri.warnings = r.warnings;
  return ri;
}

}  // namespace sc::fit
